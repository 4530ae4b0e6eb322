design:
  meta:
    upper: shirt
