design:
  meta:
    upper: Shirt
  left:
    enable_asym: true
    shirt:
      strapless: true
