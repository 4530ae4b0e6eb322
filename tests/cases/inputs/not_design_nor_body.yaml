garment:
  upper: Shirt
  bottom: Skirt2
