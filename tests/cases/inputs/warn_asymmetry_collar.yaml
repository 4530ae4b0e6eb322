design:
  meta:
    upper: Shirt
  collar:
    component:
      style: Turtle
  left:
    enable_asym: true
