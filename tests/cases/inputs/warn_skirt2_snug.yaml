design:
  meta:
    bottom: Skirt2
  skirt:
    ruffle: 1.5
