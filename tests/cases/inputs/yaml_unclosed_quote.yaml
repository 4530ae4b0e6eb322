design:
  meta:
    upper: "Shirt
  shirt:
    length: 1.2
