design:
  shirt:
    length: !cm 120
