design:
  meta:
    upper: Shirt
  collar:
    component:
      style: "None"
