design:
  meta:
    upper: Shirt
  shirt:
    length: .nan
