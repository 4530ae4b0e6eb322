design:
  meta:
    upper: Shirt
  collar:
    f_collar: TrapezoidNeckHalf
    fc_angle: true
