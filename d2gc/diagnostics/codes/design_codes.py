"""Codes for design documents: keys, types, ranges, options, and GarmentCode's silent rules."""

from d2gc.diagnostics.codes import code

CODES = (
    code("unknown-key", "error", "Unknown parameter or group",
         """The key is not one of the 122 GarmentCode design parameters or their groups (or,
         in a body, not one of the 26 measurements). A misspelt key would otherwise be
         ignored and the parameter would silently keep its default. ctx.candidates lists the
         closest known names.""",
         "Check the spelling; `d2gc schema design` (or `d2gc schema body`) lists every name."),
    code("wrong-type", "error", "Value of the wrong type",
         """The value's type does not match the parameter: bools take true/false, int
         parameters take whole numbers, float parameters take numbers, selects take one of
         their options. Quoted numbers and quoted booleans are strings.""",
         "Write a value of the parameter's type (true/false, a number, or one of its options), without quotes."),
    code("out-of-range", "error", "Value outside the parameter's range",
         """The number lies outside the range GarmentCode defines for the parameter (the
         JSON output gives it as ctx.min, ctx.max and ctx.unit). GarmentCode itself does not check ranges and may
         produce broken geometry or crash outside them; d2gc refuses the value.""",
         "Use a value inside the parameter's range; `d2gc schema design` lists the ranges."),
    code("option-not-allowed", "error", "Option not allowed",
         """A select parameter got a value that is not one of its options (listed in the message;
         ctx.allowed in the JSON output).
         Options are case-sensitive; for a nullable select, null means none.""",
         "Use one of the options the message lists (they are case-sensitive)."),
    code("number-not-finite", "error", "Number is NaN or infinite",
         """NaN, infinity, or a literal too large to be a float (such as 1e999) cannot be a
         measurement or a design value.""",
         "Write a finite number."),
    code("gc-leaf-malformed", "error", "GarmentCode parameter entry without a value",
         """In GarmentCode's format every parameter is a mapping with the value under `v`
         (and `range`, `type`, `default_prob` for the sampler). This entry is a mapping but
         has no `v`, or has keys GarmentCode does not write.""",
         "Write the value as `v: VALUE`, or use the plain format `name: VALUE`."),
    code("design-empty", "error", "The design has no garment",
         """meta.upper, meta.wb and meta.bottom are all null, so there is nothing to build.
         GarmentCode's own default.yaml is such a design (a template for its sampler, not a
         garment). d2gc refuses it everywhere (validate, compile, drape, lint), so that a design
         that validates also compiles.""",
         "Set meta.upper (Shirt, FittedShirt) or meta.bottom (e.g. Skirt2, Pants)."),
    code("param-inactive", "info", "Parameter has no effect in this design",
         """The parameter was given, but the garment the design selects does not read it
         (for example skirt.* without a Skirt2, or left.* without left.enable_asym). The
         value is kept in the file but changes nothing.""",
         "Remove it, or select the garment that uses it."),
    code("rule-strapless-needs-fitted-shirt", "warning", "Strapless is only built for FittedShirt",
         """GarmentCode honours shirt.strapless only when meta.upper is FittedShirt; for a
         loose Shirt the flag is ignored and shoulders, sleeves and collar are built.""",
         "Set meta.upper to FittedShirt, or shirt.strapless to false."),
    code("rule-asymmetry-drops-collar", "warning", "Asymmetric tops get no collar pieces",
         """With left.enable_asym on, GarmentCode sets collar.component.style to null on both
         halves (a collar cannot join two different necklines), and the left half copies
         shirt.length, collar.fc_depth and collar.bc_depth from the right.""",
         "Turn left.enable_asym off to keep the collar, or drop collar.component.style."),
    code("rule-waistband-lowers-rise", "warning", "Waistband would rise above the waist",
         """The waistband's top sits at rise + waistband.width (in fractions of the
         waist-to-hip distance). When that exceeds 1 GarmentCode lowers the band's rise to
         1 - waistband.width so the band ends at the waist, and the lower rise the design asks
         for does not hold; ctx.effective is the rise used. A bottom at rise 1 (the default)
         with a band is not reported: the band then simply sits from the waist down.""",
         "Lower waistband.width or the bottom's rise so their sum is at most 1."),
    code("rule-cuff-length-capped", "warning", "Cuff longer than 70% of the sleeve",
         """A cuff takes its length off the sleeve; GarmentCode caps it at 70% of the sleeve
         length (sleeve.cuff.cuff_len <= 0.7 x sleeve.length, both fractions of the arm).
         ctx.effective is the cuff length used.""",
         "Shorten the cuff or lengthen the sleeve."),
    code("rule-armhole-shape-unused", "info", "Armhole shape only applies without sleeves",
         """sleeve.armhole_shape chooses the cut of a sleeveless armhole. With sleeves the
         armhole is always the curved one that fits the sleeve cap.""",
         "Set sleeve.sleeveless to true to use the shape, or leave it at ArmholeCurve."),
    code("rule-fitted-shirt-forces-rise", "warning", "A FittedShirt puts the bottom at the waist",
         """A FittedShirt ends at the natural waist, so GarmentCode builds the bottom with rise
         1 whatever its own rise parameter says. ctx.effective is the rise used.""",
         "Leave the rise at 1, or use a loose Shirt to keep a lower rise."),
    code("rule-lone-waistband", "warning", "A waistband alone",
         """The design has a waistband but no bottom and no upper garment. GarmentCode builds the
         band, but its own sampler rejects such designs as not being a garment.""",
         "Add a bottom (meta.bottom) or drop the waistband."),
    code("rule-skirt-needs-snug-waistband", "warning", "Skirt will not stay up without a snug waistband",
         """GarmentCode's sampler rejects these combinations because the skirt slides off the body
         in simulation: a gathered Skirt2 (skirt.ruffle > 1) without a snug waistband
         (meta.wb set and waistband.waist = 1), and a long or very full circle skirt (length >
         0.5 or suns > 0.75) without a snug, wide (width > 0.25) waistband. The pattern is still
         built; the drape may fail.""",
         "Add a snug waistband (meta.wb, waistband.waist 1) or reduce the gathering/fullness."),
    code("rule-sleeve-angle-below-shoulder", "info", "Sleeve angle below the shoulder slope",
         """The sleeve cannot point below the shoulder slope: when sleeve.sleeve_angle is smaller
         than the body's shoulder_incl GarmentCode uses the shoulder slope instead
         (ctx.effective, degrees).""",
         "Use a sleeve angle of at least the body's shoulder_incl to see an effect."),
    code("rule-standing-shoulder-ignored", "warning", "Standing shoulder needs a steeper sleeve",
         """A standing shoulder is built only when the sleeve angle exceeds the shoulder slope
         by more than 5 degrees; otherwise GarmentCode ignores sleeve.standing_shoulder.""",
         "Raise sleeve.sleeve_angle more than 5 degrees above the body's shoulder slope, or turn the standing "
         "shoulder off."),
    code("allowance-invalid", "error", "Seam allowance section not understood",
         """The design's `allowance:` section (docs/print.md) gives the seam allowances of the
         printed pattern: `seam` and `hem` in cm, and `edges` mapping `panel/edge` (the panel's
         name and the edge's index in the pattern JSON's `edges` list, from 0, or the edge's label)
         to cm. A value that is not a number from 0 to 10 cm (ctx.max), a key other than these, or
         an edge key without a `/` is refused: nothing of the section is used.""",
         "Write `allowance: {seam: 1, hem: 3, edges: {\"panel_name/2\": 1.5}}` with numbers of cm from 0 to 10."),
    code("allowance-edge-unknown", "warning", "Allowance for an edge the pattern does not have",
         """An `allowance.edges` key names a panel the compiled pattern does not have, or an edge
         index or label that panel does not have (ctx.panels lists the panels, ctx.edges the
         panel's edge count and labels). The override is ignored; the other allowances apply.""",
         "Use a panel name and an edge index (or label) of the pattern JSON; `d2gc compile --format json` "
         "writes it."),
)
