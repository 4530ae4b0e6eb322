"""Codes for whole-garment checks: designs the garment library builds but GarmentCode rejects, and
values the library clamps (with a warning) where GarmentCode would build a self-intersecting panel."""

from d2gc.diagnostics.codes import code

CODES = (
    code("garment-too-long", "error", "The garment is longer than the body allows",
         """GarmentCode rejects a garment whose total length (the upper garment's length, plus
         the waistband's height, plus the lower garment's length, each measured as
         GarmentCode's length() measures it) is more than 1 cm longer than the body below the
         head (body.height - body.head_l). No pattern is written. ctx.length is the total,
         ctx.limit the allowed length, ctx.excess the difference, ctx.parts the length of
         each part, ctx.params the design parameters that set those lengths and ctx.values
         their values, and ctx.suggestions, as every diagnostic gives them ({param, value,
         from}, in the hint's order), for each parameter that can do it alone the largest value
         (rounded down to two decimals, inside the parameter's range) that would make the
         garment fit. A part's length is GarmentCode's, quirks included: an AsymmSkirtCircle counts
         only its side seam, a loose Shirt its back panel's height, a FittedShirt ends at
         the waist.""",
         "Shorten the upper garment, the waistband or the lower garment (the parameters the message names)."),
    code("garment-hem-curve-clamped", "warning", "A gore's hem curve is limited so it cannot cross the side seams",
         """SkirtManyPanels curves each gore's hem as a circular arc whose sag is
         flare-skirt.skirt-many-panels.panel_curve times the hem's chord. A negative value
         curves the hem up into the gore; the arc then leaves each hem corner at an angle of
         2·atan(2·|panel_curve|) above the chord. Once that angle reaches the angle at which the
         side seam rises from the hem (atan of the gore's length over its flare), the hem runs
         outside the gore, turns back and crosses the side seam: GarmentCode builds that pattern
         as it is, self-intersecting (its corpus case panel_curve = -0.35 on the default skirt
         is one). d2gc instead limits the curve so that the hem leaves each corner at least 1
         degree below the side seam (and its highest point stays 1 cm below the waist), builds
         the gore with that value, and reports this warning. ctx.param is the parameter,
         ctx.value the design's value, ctx.effective the value used, ctx.hem_angle the angle
         the design's value would give and ctx.side_angle the side seam's angle (degrees).
         Values at or above ctx.effective build exactly as in GarmentCode.""",
         "Use a less negative panel_curve (at least the value used); more flare (flare-skirt.suns) or a longer "
         "skirt steepens the side seams and allows a deeper curve."),
)
