design:
  meta:
    upper: Shirt
  shirt:
    width: {value: 1.1}
