# A gathered knee-length skirt (GarmentCode's Skirt2) on a straight waistband.
# Every parameter not given here takes its default; `d2gc normalize` shows them all.
design:
  meta:
    bottom: Skirt2
    wb: StraightWB
  skirt:
    length: 0.3      # below the hip line, as a fraction of the leg
    ruffle: 1.3      # waist gathering
  waistband:
    waist: 1.0       # snug
    width: 0.2       # fraction of the waist-to-hip distance
