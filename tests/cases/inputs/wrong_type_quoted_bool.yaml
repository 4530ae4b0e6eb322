design:
  meta:
    upper: Shirt
  sleeve:
    sleeveless: 'false'
