design:
  shirt:
    length: 1.5
