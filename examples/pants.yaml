# Wide-leg pants with a straight waistband and flared cuffs.
design:
  meta:
    bottom: Pants
    wb: StraightWB
  pants:
    length: 0.8
    width: 1.3
    flare: 1.1
    cuff:
      type: CuffBand
