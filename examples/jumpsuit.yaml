# A sleeveless fitted top with full-length pants.
design:
  meta:
    upper: FittedShirt
    bottom: Pants
  sleeve:
    sleeveless: true
    armhole_shape: ArmholeCurve
  pants:
    length: 0.85
    width: 1.2
