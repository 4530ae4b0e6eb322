design:
  meta:
    upper: Shirt
  shirt:
    width: -1.05
