# A three-tier gathered skirt on a straight waistband: a short top tier and two gathered tiers.
design:
  meta:
    bottom: SkirtLevels
    wb: StraightWB
  levels-skirt:
    base: Skirt2
    level: Skirt2
    num_levels: 2
    level_ruffle: 1.4
    length: 0.7
    base_length_frac: 0.3
    rise: 0.8
  skirt:
    ruffle: 1.0
