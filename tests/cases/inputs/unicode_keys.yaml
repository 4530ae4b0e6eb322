design:
  meta:
    upper: Shirt
  ärmel:
    länge: 0.5
  shirt:
    längé: 1.2
    "👕": 1
