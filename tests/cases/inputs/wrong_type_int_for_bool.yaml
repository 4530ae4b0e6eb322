design:
  meta:
    upper: Shirt
  sleeve:
    sleeveless: 0
