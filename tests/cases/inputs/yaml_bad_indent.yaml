design:
  meta:
    upper: Shirt
   bottom: Skirt2
