# Written by hand: a Skirt2 on a StraightWB with skirt.length, rise, ruffle, flare and
# bottom_cut at their extremes (shortest skirt, lowest rise, deepest cut, widest band).
design:
  meta:
    upper: null
    wb: StraightWB
    bottom: Skirt2
  waistband:
    waist: 1.3
    width: 0.5
  skirt:
    length: -0.2
    rise: 0.5
    ruffle: 2
    bottom_cut: 0.9
    flare: 20
