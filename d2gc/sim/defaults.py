"""The drape's defaults that the command line shows in its help, in a module that loads nothing
else (the simulator itself is imported only when a drape runs)."""

#: the frame cap: GarmentCodeData's max_sim_steps (the drape ends sooner once the cloth is at rest)
FRAME_CAP = 2400
