# The lint configuration of the built-in garment library (`d2gc lint d2gc/library`).
#
# known_infeasible: the corners of the parameter space (one design parameter at its minimum or
# maximum, everything else at its default) where no valid pattern exists, because GarmentCode's
# own construction self-intersects there and d2gc has no faithful way to avoid it. The lint
# reports such a corner as an info (lint-corner-known-infeasible) only while it fails exactly as
# declared here: with these error codes, in these panels. Any other failure at the same corner is
# still an error, and an entry whose corner builds is a warning (lint-known-infeasible-stale).
# `d2gc compile` still reports the self-intersection for such designs: nothing is hidden from a
# user. Where d2gc can avoid the geometry it clamps instead, with a warning (for instance
# flare-skirt.skirt-many-panels.panel_curve, garment-hem-curve-clamped), and lists nothing here.
# Each decision is explained in docs/deviations.md ("Infeasible corners of the library").
known_infeasible:
  - param: collar.fc_depth
    value: 2
    codes: [pattern-self-intersection]
    panels: [right_ftorso, left_ftorso]
    garmentcode: >-
      builds the same self-intersecting front panels (corpus sweep_collar.fc_depth__2:
      self_intersecting; fc_depth 1.15 is valid)
    reason: >-
      The front neckline is GarmentCode's CircleNeckHalf (the default collar.f_collar): an arc
      of the circle through both neck points and the neckline's bottom. At fc_depth 2 the depth
      is clamped as GarmentCode clamps it, to 1 cm above the hem (42.5 cm on the mean body),
      while the half neck is 10.8 cm wide; the circle's radius is then 22.6 cm and the arc
      bulges 11.8 cm past the neck point towards the side, across the armhole, the side dart
      and the hem dart. A faithful clamp would need the depth at which this arc (or another
      neckline shape) first touches the armhole curve and the darts, a curve intersection the
      garment language cannot compute; a plain depth bound would change necklines GarmentCode
      builds validly.
  - param: collar.bc_depth
    value: 2
    codes: [pattern-self-intersection]
    panels: [right_btorso, left_btorso]
    garmentcode: >-
      builds the same self-intersecting back panels (corpus sweep_collar.bc_depth__2:
      self_intersecting; bc_depth 1 is valid)
    reason: >-
      As for collar.fc_depth, on the back: the CircleNeckHalf back neckline, clamped by
      GarmentCode to 1 cm above the back's hem (36.5 cm deep for a 10.8 cm half neck on the mean
      body), is an arc of radius 19.8 cm that bulges 9 cm past the neck point, across the
      armhole and the back's waist darts. No faithful clamp exists for the same reason.
  - param: godet-skirt.insert_depth
    value: 50
    codes: [pattern-self-intersection]
    panels: [skirt_back]
    garmentcode: >-
      builds the same self-intersecting back panel (corpus sweep_godet_skirt.insert_depth__50:
      self_intersecting; insert_depth 30 is valid)
    reason: >-
      On its default PencilSkirt base, a GodetSkirt cuts a triangle into the hem for each
      insert, as tall as the insert's slanted side allows: at insert_depth 50 the cuts reach
      49 cm up a 59 cm panel (pencil-skirt.length 0.4 on the mean body), past the tips of the
      back's waist darts 38-40 cm above the hem, so the outer cuts run through the outer darts.
      A faithful clamp would need the depth at which a cut first meets a dart of the base
      panel, which the base skirt's program places and the godet cuts do not see; GarmentCode
      limits the cut only by the insert's side length.
