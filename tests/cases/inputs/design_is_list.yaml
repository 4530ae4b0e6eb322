design:
  - meta
  - shirt
