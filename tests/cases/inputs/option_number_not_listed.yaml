design:
  meta:
    bottom: SkirtManyPanels
  flare-skirt:
    skirt-many-panels:
      panel_curve: 0.2
