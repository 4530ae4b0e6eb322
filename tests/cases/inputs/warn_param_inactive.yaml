design:
  meta:
    bottom: Pants
  skirt:
    length: 0.5
  pants:
    length: 0.6
