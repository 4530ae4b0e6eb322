design:
  meta:
    upper: Shirt
  shirt:
    length: 1e308
