# A long-sleeved hoodie with banded cuffs.
design:
  meta:
    upper: Shirt
  shirt:
    length: 1.5
    width: 1.15
  collar:
    component:
      style: Hood2Panels
  sleeve:
    sleeveless: false
    length: 0.95
    cuff:
      type: CuffBand
      cuff_len: 0.1
