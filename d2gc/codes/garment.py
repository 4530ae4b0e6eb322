"""Codes for whole-garment checks: designs the garment library builds but GarmentCode rejects."""

from d2gc.codes import code

CODES = (
    code("garment-too-long", "error", "The garment is longer than the body allows",
         """GarmentCode rejects a garment whose total length (the upper garment's length, plus
         the waistband's height, plus the lower garment's length, each measured as
         GarmentCode's length() measures it) is more than 1 cm longer than the body below the
         head (body.height - body.head_l). No pattern is written. ctx.length is the total,
         ctx.limit the allowed length, ctx.excess the difference, ctx.parts the length of
         each part, ctx.parameters the design parameters that set those lengths with their
         values, and ctx.suggestions, for each of them, the largest value (rounded down to
         two decimals, inside the parameter's range) that would make the garment fit on its
         own. A part's length is GarmentCode's, quirks included: an AsymmSkirtCircle counts
         only its side seam, a loose Shirt its back panel's height, a FittedShirt ends at
         the waist.""",
         "Shorten one of the parameters in ctx.suggestions to the value given there (or less)."),
)
