# A fitted bodice with a V neck on a flared circle skirt.
design:
  meta:
    upper: FittedShirt
    bottom: SkirtCircle
  collar:
    f_collar: VNeckHalf
    fc_depth: 0.6
  flare-skirt:
    length: 0.35
    suns: 0.6
