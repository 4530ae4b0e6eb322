design:
  meta:
    bottom: GodetSkirt
  godet-skirt:
    num_inserts: 7
