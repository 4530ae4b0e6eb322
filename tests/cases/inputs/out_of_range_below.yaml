design:
  meta:
    upper: Shirt
  shirt:
    length: 0.2
