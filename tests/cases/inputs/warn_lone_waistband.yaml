design:
  meta:
    wb: FittedWB
