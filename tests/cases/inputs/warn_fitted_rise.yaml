design:
  meta:
    upper: FittedShirt
    bottom: Pants
  pants:
    rise: 0.7
