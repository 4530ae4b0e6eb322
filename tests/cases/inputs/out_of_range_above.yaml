design:
  meta:
    bottom: SkirtManyPanels
  flare-skirt:
    skirt-many-panels:
      n_panels: 40
