design:
  meta:
    upper: false
    bottom: Pants
  pants:
    length: 1e-3
    width: 5e+2
