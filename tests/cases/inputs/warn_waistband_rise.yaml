design:
  meta:
    wb: StraightWB
    bottom: PencilSkirt
  waistband:
    width: 0.5
  pencil-skirt:
    rise: 0.8
