# d2gc 0.1.0: the design and body the pattern beside this file was compiled from;
# `d2gc compile` on this file rebuilds it.
design:
  meta:
    upper: null
    wb: StraightWB
    bottom: Skirt2
  waistband:
    waist: 1.0
    width: 0.2
  shirt:
    strapless: false
    length: 1.2
    width: 1.05
    flare: 1.0
  collar:
    f_collar: CircleNeckHalf
    b_collar: CircleNeckHalf
    width: 0.2
    fc_depth: 0.4
    bc_depth: 0
    fc_angle: 95
    bc_angle: 95
    f_bezier_x: 0.3
    f_bezier_y: 0.55
    b_bezier_x: 0.15
    b_bezier_y: 0.1
    f_flip_curve: false
    b_flip_curve: false
    component:
      style: null
      depth: 7
      lapel_standing: false
      hood_depth: 1
      hood_length: 1
  sleeve:
    sleeveless: true
    armhole_shape: ArmholeCurve
    length: 0.3
    connecting_width: 0.2
    end_width: 1.0
    sleeve_angle: 10
    opening_dir_mix: 0.1
    standing_shoulder: false
    standing_shoulder_len: 5.0
    connect_ruffle: 1
    smoothing_coeff: 0.25
    cuff:
      type: null
      top_ruffle: 1
      cuff_len: 0.1
      skirt_fraction: 0.5
      skirt_flare: 1.2
      skirt_ruffle: 1.0
  left:
    enable_asym: false
    shirt:
      strapless: false
      width: 1.0
      flare: 1.0
    collar:
      f_collar: CircleNeckHalf
      b_collar: CircleNeckHalf
      width: 0.5
      fc_angle: 95
      bc_angle: 95
      f_bezier_x: 0.5
      f_bezier_y: 0.3
      b_bezier_x: 0.5
      b_bezier_y: 0.3
      f_flip_curve: false
      b_flip_curve: false
    sleeve:
      sleeveless: true
      armhole_shape: ArmholeCurve
      length: 0.3
      connecting_width: 0.2
      end_width: 1.0
      sleeve_angle: 10
      opening_dir_mix: 0.2
      standing_shoulder: false
      standing_shoulder_len: 5.0
      connect_ruffle: 1
      smoothing_coeff: 0.25
      cuff:
        type: null
        top_ruffle: 1
        cuff_len: 0.1
        skirt_fraction: 0.5
        skirt_flare: 1.2
        skirt_ruffle: 1.0
  skirt:
    length: 0.3
    rise: 1
    ruffle: 1.3
    bottom_cut: 0
    flare: 0
  flare-skirt:
    length: 0.2
    rise: 1
    suns: 0.75
    skirt-many-panels:
      n_panels: 4
      panel_curve: 0
    asymm:
      front_length: 0.5
    cut:
      add: false
      depth: 0.5
      width: 0.1
      place: -0.5
  godet-skirt:
    base: PencilSkirt
    insert_w: 15
    insert_depth: 20
    num_inserts: 4
    cuts_distance: 5
  pencil-skirt:
    length: 0.4
    rise: 1
    flare: 1.0
    low_angle: 0
    front_slit: 0
    back_slit: 0
    left_slit: 0
    right_slit: 0
    style_side_cut: null
  levels-skirt:
    base: PencilSkirt
    level: Skirt2
    num_levels: 1
    level_ruffle: 1.0
    length: 0.5
    rise: 1
    base_length_frac: 0.5
  pants:
    length: 0.3
    width: 1.0
    flare: 1.0
    rise: 1.0
    cuff:
      type: null
      top_ruffle: 1.0
      cuff_len: 0.1
      skirt_fraction: 0.5
      skirt_flare: 1.2
      skirt_ruffle: 1.0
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
  waist: 84.3338
  waist_back_width: 39.1358
  waist_line: 36.8913
  waist_over_bust_line: 40.5603
  wrist: 16.5945
