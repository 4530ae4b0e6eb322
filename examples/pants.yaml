# Wide-leg pants with a straight waistband and cuffs.
design:
  meta:
    bottom: Pants
    wb: StraightWB
  pants:
    length: 0.8
    width: 1.3
    flare: 1.1
    rise: 0.8        # the pants start where the band ends, at the waist
    cuff:
      type: CuffBand
