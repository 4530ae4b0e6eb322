design:
  meta:
    bottom: GodetSkirt
  godet-skirt:
    insert_w: 20.5
