design:
  meta:
    upper: Shirt
  collar:
    length: 1.5
