design:
  meta:
    upper: Shirt
  sleeve:
    sleeveless: false
    sleeve_angle: 20
    standing_shoulder: true
