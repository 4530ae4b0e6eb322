design:
  meta:
    upper: Shirt
  1: 2
  [a, b]: 3
