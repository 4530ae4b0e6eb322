design:
  shirt:
    length: 1.2
    width: 1.1
    length: 1.4
  meta:
    upper: Shirt
