design:
  meta: {upper: Shirt, bottom: Skirt2
  shirt:
    length: 1.2
