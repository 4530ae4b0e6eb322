design:
  meta:
    upper: Shirt
  sleeve:
    sleeveless: false
    lenght: 0.5
