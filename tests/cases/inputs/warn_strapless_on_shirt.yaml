design:
  meta:
    upper: Shirt
  shirt:
    strapless: true
