design:
  meta:
    upper: Shirt
desgin_notes: a loose tee
