design:
  meta:
    upper:
      v: Shirt
      range: [FittedShirt, Shirt, null]
      type: select_null
  shirt:
    length: 4.0
    width:
      v: 2.0
      range: [1.0, 1.3]
      type: float
