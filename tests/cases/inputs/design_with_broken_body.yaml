design:
  meta:
    upper: Shirt
body:
  arm_length: 53.9697
  arm_pose_angle: 45.483
  armscye_depth: 12.8679
  back_width: 47.6761
  bum_points: 18.2342
  bust: 99.8407
  bust_line: 25.6947
  bust_points: 16.9463
  crotch_hip_diff: 8.81363
  head_l: 26.3262
  height: 171.99
  hip_back_width: 54.8237
  hip_inclination: 9.86489
  hips: 103.478
  hips_line: 23.4837
  leg_circ: 60.2039
  neck_w: 18.9328
  shoulder_incl: 21.6777
  shoulder_w: 36.4568
  underbust: 86.2455
  vert_bust_line: 21.1388
  waist: 0.84
  waist_back_width: 39.1358
  waist_line: 36.8913
  waist_over_bust_line: 40.5603
