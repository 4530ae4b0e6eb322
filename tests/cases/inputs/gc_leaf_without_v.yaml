design:
  meta:
    upper:
      v: Shirt
      range: [FittedShirt, Shirt, null]
      type: select_null
  shirt:
    length:
      range: [0.5, 3.5]
      type: float
      default_prob: 0.7
