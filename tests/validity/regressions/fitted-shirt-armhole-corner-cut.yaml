# shrunk by Hypothesis in space:
# AssertionError: error-without-parameters ('geometry-error',) : ["[geometry-error] cut_corner: the armhole does not fit into its panel corner: it would meet the edges at parameters 1.001 (lower edge) and 0.9329 (upper edge), outside 0..1 (GarmentCode crashes on this design too) ctx={'reason': 'corner-cut-does-not-fit', 'lower_param': 1.0014902489301538, 'upper_param': 0.9329168173770849}"]
# assert 'error-without-parameters' in ('valid', 'infeasible-with-diagnostic')
design:
  meta:
    upper: FittedShirt
    wb: StraightWB
    bottom: SkirtCircle
  waistband:
    width: 0.1
  shirt:
    length: 0.5
    width: 1.0
    flare: 0.7
  collar:
    width: -0.5
    fc_depth: 0.3
    fc_angle: 70
    bc_angle: 70
    f_bezier_x: 0.05
    f_bezier_y: 0.05
    b_bezier_x: 0.05
    b_bezier_y: 0.05
    component:
      style: Turtle
      depth: 2
  sleeve:
    sleeveless: false
    armhole_shape: ArmholeSquare
    length: 0.1
    connecting_width: 2
    end_width: 0.2
    opening_dir_mix: -0.9
    standing_shoulder_len: 4
    smoothing_coeff: 0.1
    cuff:
      type: CuffBand
      cuff_len: 0.05
      skirt_fraction: 0.1
      skirt_flare: 1
  left:
    shirt:
      flare: 0.7
    collar:
      width: 0
      fc_angle: 70
      bc_angle: 70
      f_bezier_x: 0.05
      f_bezier_y: 0.05
      b_bezier_x: 0.05
      b_bezier_y: 0.05
    sleeve:
      sleeveless: false
      armhole_shape: ArmholeSquare
      length: 0.1
      connecting_width: 0
      end_width: 0.2
      opening_dir_mix: -0.9
      standing_shoulder_len: 4
      smoothing_coeff: 0.1
      cuff:
        type: CuffBand
        cuff_len: 0.05
        skirt_fraction: 0.1
        skirt_flare: 1
  skirt:
    length: -0.2
    rise: 0.5
    ruffle: 1
  flare-skirt:
    length: -0.2
    rise: 0.5
    suns: 0.1
    skirt-many-panels:
      panel_curve: -0.35
    asymm:
      front_length: 0.1
    cut:
      depth: 0.05
      width: 0.05
      place: -1
  godet-skirt:
    base: Skirt2
    insert_w: 10
    insert_depth: 10
    cuts_distance: 0
  pencil-skirt:
    length: 0.2
    rise: 0.5
    flare: 0.6
    low_angle: -30
    style_side_cut: Sun
  levels-skirt:
    base: Skirt2
    length: 0.2
    rise: 0.5
    base_length_frac: 0.2
  pants:
    length: 0.2
    flare: 0.5
    rise: 0.5
    cuff:
      type: CuffBand
      cuff_len: 0.05
      skirt_fraction: 0.1
      skirt_flare: 1
body:
  arm_length: 51.594
  arm_pose_angle: 45.487
  armscye_depth: 12.6489
  back_width: 46.1652
  bum_points: 17.6707
  bust: 97.4076
  bust_line: 25.5656
  bust_points: 16.212
  crotch_hip_diff: 7.8731
  head_l: 25.5328
  height: 166.194
  hip_back_width: 55.6788
  hip_inclination: 12.6783
  hips: 104.091
  hips_line: 22.6309
  leg_circ: 60.6592
  neck_w: 17.772
  shoulder_incl: 20.905
  shoulder_w: 34.7129
  underbust: 80.7483
  vert_bust_line: 20.7686
  waist: 80.3442
  waist_back_width: 37.7747
  waist_line: 35.7549
  waist_over_bust_line: 39.9902
  wrist: 15.8636
