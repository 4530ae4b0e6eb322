# Shrunk from the fuzz run (seed 0, design 24) on the default body: a Turtle collar with the
# back neckline 2.0 deep self-intersects; neither dropping the collar nor a shallower back
# neckline repairs it alone, both together do: the repair's pair search finds them.
design:
  meta:
    upper: Shirt
  collar:
    f_collar: CurvyNeckHalf
    width: -0.5
    fc_depth: 0.96
    bc_depth: 2.0
    component:
      style: Turtle
  sleeve:
    connecting_width: 2.0
