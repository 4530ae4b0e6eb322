design:
  meta:
    upper: Shirt  # für den Sommer
