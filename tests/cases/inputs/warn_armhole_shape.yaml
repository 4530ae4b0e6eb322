design:
  meta:
    upper: Shirt
  sleeve:
    sleeveless: false
    armhole_shape: ArmholeSquare
