design:
  meta:
    bottom: Skrit2
