design:
  meta:
    upper:
      v: Shirt
      type: select_null
      value: FittedShirt
