design:
  meta:
    upper: Shirt
  collar:
    f_collar: TrapezoidNeckHalf
    fc_angle: 123456789012345678901234567890
