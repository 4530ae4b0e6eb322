design:
  meta:
    upper: Shirt
  sleeve:
    sleeveless: false
    cuff:
      typ: CuffBand
