design:
  meta:
    upper: Shirt
  collar:
    f_collar: None
