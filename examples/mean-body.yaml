# A d2gc body: GarmentCode's 26 body measurements, in centimetres and degrees.
# These are the embedded default body's, GarmentCode's mean_all (MIT licence,
# (c) 2024 Maria Korosteleva). Only `height` is required: the measurements left out are
# estimated from the ones given (`d2gc explain body-estimated`). Use the file with
# `d2gc compile DESIGN --body FILE`, as a body.yaml beside the designs, or paste its
# `body:` section into a design file.
body:
  # Shoulder point to wrist, along the arm. cm, plausible 30 to 95.
  arm_length: 53.9697
  # Angle of the body model's arms from horizontal (0 = T-pose, about 45 = A-pose); sleeves are
  # rotated to it. deg, plausible 0 to 90.
  arm_pose_angle: 45.483
  # Shoulder to the bottom of the armpit, measured on the back. cm, plausible 6 to 35.
  armscye_depth: 12.8679
  # Back part of the bust circumference, between the side lines. cm, plausible 20 to 100.
  back_width: 47.6761
  # Distance between the two fullest points of the buttocks. cm, plausible 5 to 30.
  bum_points: 18.2342
  # Bust circumference through the bust points, level with the floor. cm, plausible 50 to 200.
  bust: 99.8407
  # From the shoulder at the neck side down to the bust point, along the body. cm, plausible 13
  # to 50.
  bust_line: 25.6947
  # Distance between the two bust points. cm, plausible 5 to 40.
  bust_points: 16.9463
  # Vertical distance from the hip line down to the crotch. cm, plausible 2 to 30.
  crotch_hip_diff: 8.81363
  # From the nape of the neck to the top of the head. cm, plausible 12 to 40.
  head_l: 26.3262
  # Total body height. cm, plausible 100 to 230.
  height: 171.99
  # Back part of the hip circumference, between the side lines. cm, plausible 20 to 110.
  hip_back_width: 54.8237
  # Slope of the side from the waist to the hips (0 = vertical). deg, plausible -15 to 40.
  hip_inclination: 9.86489
  # Hip circumference through the fullest point of the buttocks, level with the floor. cm,
  # plausible 50 to 200.
  hips: 103.478
  # Vertical distance from the waist down to the hip line. cm, plausible 8 to 45.
  hips_line: 23.4837
  # Thigh circumference at its fullest, one leg. cm, plausible 32 to 120.
  leg_circ: 60.2039
  # Width of the base of the neck, seen from the back. cm, plausible 6 to 34.
  neck_w: 18.9328
  # Slope of the shoulder from the neck to the shoulder point, against the horizontal. deg,
  # plausible 1 to 46.
  shoulder_incl: 21.6777
  # Shoulder point to shoulder point, across the back. cm, plausible 22 to 49.
  shoulder_w: 36.4568
  # Circumference just below the bust. cm, plausible 45 to 190.
  underbust: 86.2455
  # Vertical distance from the nape down to the bust line (GarmentCode uses bust_line when it is
  # absent). cm, plausible 15 to 37.
  vert_bust_line: 21.1388
  # Waist circumference, between the ribs and the hip bones. cm, plausible 40 to 200.
  waist: 84.3338
  # Back part of the waist circumference, between the side lines. cm, plausible 15 to 100.
  waist_back_width: 39.1358
  # From the nape down to the waist, along the back. cm, plausible 27 to 65.
  waist_line: 36.8913
  # From the neck side over the bust down to the waist, along the front. cm, plausible 20 to 75.
  waist_over_bust_line: 40.5603
  # Wrist circumference. cm, plausible 8 to 35.
  wrist: 16.5945
