design:
  meta:
    upper: Shirt
  sleve:
    length: 0.5
