design:
  meta:
    bottom: SkirtCircle
  flare-skirt:
    length: 0.7
