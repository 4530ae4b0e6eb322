"""Training data for the projector (:mod:`d2gc.agents.projector`), reproducible from a seed.

* :mod:`d2gc.agents.data.sampling` -- valid designs over the whole space, on several bodies,
  with the parameters each one's compile reads;
* :mod:`d2gc.agents.data.describe` -- descriptions of a design generated from its parameters
  through the vocabulary's labels, in phrasing templates split into training and held-out ones.
"""
