# The design agents' prompt set: 30 garments described in words, each with the attributes a design
# made from it must have, as predicates over the effective design (every parameter; those a file
# leaves out take their defaults). A predicate is "OP VALUE": OP one of == != < <= > >= in; VALUE is
# YAML (null, a number, a name, or a list for `in`). bench/agents_eval.py runs the set per backend.
prompts:
  # --- tops -------------------------------------------------------------------------------------
  - id: tee-short-sleeves
    kind: top
    text: a loose t-shirt with short sleeves
    expect: {meta.upper: "== Shirt", meta.bottom: "== null", sleeve.sleeveless: "== false", sleeve.length: "<= 0.35"}
  - id: long-sleeve-shirt
    kind: top
    text: a regular shirt with long sleeves and a round neckline
    expect: {meta.upper: "== Shirt", sleeve.sleeveless: "== false", sleeve.length: ">= 0.9", collar.f_collar: "== CircleNeckHalf"}
  - id: tank-top
    kind: top
    text: a sleeveless tank top with a deep v-neck
    expect: {meta.upper: "in [Shirt, FittedShirt]", sleeve.sleeveless: "== true", collar.f_collar: "== VNeckHalf", collar.fc_depth: ">= 0.7"}
  - id: oversized-tunic
    kind: top
    text: an oversized tunic with three-quarter sleeves
    expect: {meta.upper: "== Shirt", shirt.width: ">= 1.15", shirt.length: ">= 1.5", sleeve.length: "in [0.7]"}
  - id: cropped-top
    kind: top
    text: a cropped top with cap sleeves
    expect: {meta.upper: "== Shirt", shirt.length: "< 1.0", sleeve.sleeveless: "== false", sleeve.length: "<= 0.15"}
  - id: strapless-bodice
    kind: top
    text: a strapless fitted bodice
    expect: {meta.upper: "== FittedShirt", shirt.strapless: "== true", meta.bottom: "== null"}
  - id: turtleneck
    kind: top
    text: a long-sleeved top with a turtleneck
    expect: {meta.upper: "in [Shirt, FittedShirt]", collar.component.style: "== Turtle", sleeve.length: ">= 0.9"}
  - id: puff-sleeve-blouse
    kind: top
    text: a blouse with elbow-length puff sleeves and a square neckline
    expect: {meta.upper: "== Shirt", sleeve.connect_ruffle: ">= 1.5", sleeve.length: "in [0.5]", collar.f_collar: "== SquareNeckHalf"}
  - id: bell-sleeves
    kind: top
    text: a top with long bell sleeves
    expect: {meta.upper: "in [Shirt, FittedShirt]", sleeve.end_width: ">= 1.5", sleeve.length: ">= 0.9"}
  - id: one-shoulder
    kind: top
    text: an asymmetric one-shoulder top
    expect: {meta.upper: "in [Shirt, FittedShirt]", left.enable_asym: "== true"}
  # --- hoods ------------------------------------------------------------------------------------
  - id: hoodie
    kind: hood
    text: a hoodie with long sleeves and cuffs
    expect: {meta.upper: "== Shirt", collar.component.style: "== Hood2Panels", sleeve.length: ">= 0.9", sleeve.cuff.type: "!= null"}
  - id: sleeveless-hoodie
    kind: hood
    text: a sleeveless hooded top
    expect: {meta.upper: "in [Shirt, FittedShirt]", collar.component.style: "== Hood2Panels", sleeve.sleeveless: "== true"}
  - id: hooded-dress
    kind: hood
    text: a hooded dress with a knee-length skirt
    expect: {meta.upper: "in [Shirt, FittedShirt]", collar.component.style: "== Hood2Panels", meta.bottom: "!= null"}
  - id: tall-hood
    kind: hood
    text: a short-sleeved shirt with a tall, roomy hood
    expect: {meta.upper: "== Shirt", collar.component.style: "== Hood2Panels", collar.component.hood_length: ">= 1.2", sleeve.length: "<= 0.35"}
  # --- pants ------------------------------------------------------------------------------------
  - id: wide-leg-pants
    kind: pants
    text: wide-leg full-length pants with a straight waistband
    expect: {meta.bottom: "== Pants", pants.width: ">= 1.2", pants.length: ">= 0.8", meta.wb: "== StraightWB"}
  - id: shorts
    kind: pants
    text: a pair of shorts
    expect: {meta.bottom: "== Pants", pants.length: "<= 0.3", meta.upper: "== null"}
  - id: joggers
    kind: pants
    text: joggers with a band cuff at the ankle
    expect: {meta.bottom: "== Pants", pants.cuff.type: "== CuffBand", pants.length: ">= 0.7"}
  - id: flared-trousers
    kind: pants
    text: flared trousers, ankle length, low-rise
    expect: {meta.bottom: "== Pants", pants.flare: ">= 1.1", pants.rise: "<= 0.7"}
  - id: capri
    kind: pants
    text: slim capri pants
    expect: {meta.bottom: "== Pants", pants.length: "in [0.65]", pants.width: "<= 1.1"}
  - id: bermuda
    kind: pants
    text: bermuda shorts with a fitted waistband
    expect: {meta.bottom: "== Pants", pants.length: "in [0.4]", meta.wb: "== FittedWB"}
  # --- skirts -----------------------------------------------------------------------------------
  - id: pencil-skirt
    kind: skirt
    text: a knee-length pencil skirt with a fitted waistband
    expect: {meta.bottom: "== PencilSkirt", pencil-skirt.length: "in [0.45]", meta.wb: "== FittedWB", meta.upper: "== null"}
  - id: circle-skirt-mini
    kind: skirt
    text: a mini circle skirt
    expect: {meta.bottom: "== SkirtCircle", flare-skirt.length: "<= 0.25"}
  - id: maxi-gathered
    kind: skirt
    text: a floor-length gathered skirt with a straight waistband
    expect: {meta.bottom: "== Skirt2", skirt.length: ">= 0.85", meta.wb: "== StraightWB"}
  - id: tiered-skirt
    kind: skirt
    text: a midi tiered skirt
    expect: {meta.bottom: "== SkirtLevels", levels-skirt.length: ">= 0.6"}
  - id: high-low-skirt
    kind: skirt
    text: a high-low skirt with a dramatic hem
    expect: {meta.bottom: "== AsymmSkirtCircle"}
  - id: godet-skirt
    kind: skirt
    text: a mermaid skirt with godet inserts
    expect: {meta.bottom: "== GodetSkirt"}
  - id: slit-pencil
    kind: skirt
    text: an ankle-length pencil skirt with a high back slit
    expect: {meta.bottom: "== PencilSkirt", pencil-skirt.length: ">= 0.8", pencil-skirt.back_slit: ">= 0.5"}
  # --- dresses ----------------------------------------------------------------------------------
  - id: fit-and-flare
    kind: dress
    text: a sleeveless fitted bodice with a full circle midi skirt
    expect: {meta.upper: "== FittedShirt", meta.bottom: "== SkirtCircle", flare-skirt.suns: ">= 1.0", flare-skirt.length: "in [0.65]"}
  - id: shirt-dress
    kind: dress
    text: a knee-length shirt dress with short sleeves
    expect: {meta.upper: "== Shirt", shirt.length: ">= 2.0", sleeve.length: "<= 0.35"}
  - id: strapless-gown
    kind: dress
    text: a strapless fitted bodice with a floor-length pencil skirt
    expect: {meta.upper: "== FittedShirt", shirt.strapless: "== true", meta.bottom: "== PencilSkirt", pencil-skirt.length: ">= 0.8"}
