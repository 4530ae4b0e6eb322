body:
  waist: [80, 81
  hips: 100
