# A held-out set: garments described in everyday words that avoid the vocabulary's label names
# (written after the lookup backend was tuned on agents.yaml, and never tuned on). Same format.
prompts:
  - id: summer-tee
    kind: top
    text: a relaxed summer tee, sleeves stopping just above the elbow
    expect: {meta.upper: "== Shirt", sleeve.sleeveless: "== false", sleeve.length: "<= 0.5"}
  - id: office-blouse
    kind: top
    text: a work blouse whose sleeves reach the wrists
    expect: {meta.upper: "== Shirt", sleeve.sleeveless: "== false", sleeve.length: ">= 0.9"}
  - id: camisole
    kind: top
    text: a camisole with thin straps and no sleeves
    expect: {meta.upper: "in [Shirt, FittedShirt]", sleeve.sleeveless: "== true"}
  - id: boxy-sweatshirt
    kind: top
    text: a boxy sweatshirt that hangs past the hips, with full-length sleeves
    expect: {meta.upper: "== Shirt", shirt.width: ">= 1.15", sleeve.length: ">= 0.9"}
  - id: bandeau
    kind: top
    text: a tube top that leaves the shoulders bare
    expect: {meta.upper: "== FittedShirt", shirt.strapless: "== true"}
  - id: parka-hood
    kind: hood
    text: a pullover with a big hood and long sleeves
    expect: {meta.upper: "== Shirt", collar.component.style: "== Hood2Panels", sleeve.length: ">= 0.9"}
  - id: hood-vest
    kind: hood
    text: a hooded vest
    expect: {meta.upper: "in [Shirt, FittedShirt]", collar.component.style: "== Hood2Panels", sleeve.sleeveless: "== true"}
  - id: track-pants
    kind: pants
    text: track pants gathered into elastic bands at the ankles
    expect: {meta.bottom: "== Pants", pants.cuff.type: "!= null", pants.length: ">= 0.7"}
  - id: hot-pants
    kind: pants
    text: very short shorts for the beach
    expect: {meta.bottom: "== Pants", pants.length: "<= 0.3"}
  - id: palazzo
    kind: pants
    text: palazzo trousers that reach the floor
    expect: {meta.bottom: "== Pants", pants.width: ">= 1.2", pants.length: ">= 0.8"}
  - id: skater
    kind: skirt
    text: a twirly skater skirt that ends mid-thigh
    expect: {meta.bottom: "== SkirtCircle", flare-skirt.length: "<= 0.3"}
  - id: office-skirt
    kind: skirt
    text: a straight, narrow office skirt to the knee with a kick pleat at the back
    expect: {meta.bottom: "== PencilSkirt", pencil-skirt.back_slit: "> 0"}
  - id: boho-maxi
    kind: skirt
    text: a long boho skirt made of several ruffled layers
    expect: {meta.bottom: "== SkirtLevels", levels-skirt.length: ">= 0.6"}
  - id: trumpet
    kind: skirt
    text: a trumpet skirt, fitted to the knee then flaring out
    expect: {meta.bottom: "in [GodetSkirt, PencilSkirt]"}
  - id: sundress
    kind: dress
    text: a sundress with a close-fitting top, no sleeves and a swishy knee-length circle skirt
    expect: {meta.upper: "== FittedShirt", meta.bottom: "== SkirtCircle", sleeve.sleeveless: "== true"}
  - id: ball-gown
    kind: dress
    text: a ball gown, off the shoulders, with a skirt down to the floor
    expect: {meta.upper: "== FittedShirt", meta.bottom: "!= null"}
  - id: tee-dress
    kind: dress
    text: a simple t-shirt dress that reaches the knees
    expect: {meta.upper: "== Shirt", shirt.length: ">= 2.0"}
  - id: wrap-midi
    kind: dress
    text: a midi dress with a fitted bodice and elbow sleeves
    expect: {meta.upper: "== FittedShirt", meta.bottom: "!= null", sleeve.sleeveless: "== false"}
