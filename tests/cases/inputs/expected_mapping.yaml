design:
  meta:
    upper: Shirt
  sleeve: 0.5
