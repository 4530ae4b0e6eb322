design:
  meta:
    upper: Shirt
  sleeve:
    sleeveless: false
    length: 0.3
    cuff:
      type: CuffBand
      cuff_len: 0.5
