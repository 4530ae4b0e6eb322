# A loose t-shirt with short sleeves and a round neck.
design:
  meta:
    upper: Shirt
  shirt:
    length: 1.2
    width: 1.05
  sleeve:
    sleeveless: false
    length: 0.3
