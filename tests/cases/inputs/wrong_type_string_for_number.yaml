design:
  meta:
    upper: Shirt
  shirt:
    length: long
