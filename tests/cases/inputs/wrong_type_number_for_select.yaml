design:
  meta:
    upper: 1
