# A three-tier gathered skirt on a straight waistband.
design:
  meta:
    bottom: SkirtLevels
    wb: StraightWB
  levels-skirt:
    base: Skirt2
    level: Skirt2
    num_levels: 2
    level_ruffle: 1.3
    length: 0.6
  skirt:
    ruffle: 1.0
