design:
  meta:
    upper: Shirt
  shirt:
    length: .inf
    width: -.inf
