# A loose t-shirt with short sleeves and a round neck.
design:
  meta:
    upper: Shirt
  shirt:
    length: 1.2        # nape to hem, in nape-to-waist lengths: just below the waist
    width: 1.05        # chest ease
  collar:
    f_collar: CircleNeckHalf
    fc_depth: 0.3      # a high round neck
    width: 0.1
  sleeve:
    sleeveless: false
    length: 0.3
