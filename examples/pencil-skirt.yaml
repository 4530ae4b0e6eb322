# A knee-length pencil skirt with a back slit, on a fitted waistband.
design:
  meta:
    bottom: PencilSkirt
    wb: FittedWB
  pencil-skirt:
    length: 0.45
    flare: 0.95
    back_slit: 0.3
    rise: 0.8        # the skirt starts where the band ends, at the waist
