design:
  meta:
    upper: Shirt
  sleeve:
    sleeveless: false
    sleeve_angle: 15
