"""Codes for body measurement documents."""

from d2gc.codes import code

CODES = (
    code("body-missing-measurement", "error", "A body measurement is missing",
         """GarmentCode drafts from all 26 measurements (vert_bust_line may be omitted: then
         bust_line is used in its place). Without the measurement the pattern cannot be
         drafted.""",
         "Add the measurement (cm or degrees), or leave --body out to use the default mean body."),
    code("body-implausible", "error", "Body measurement outside plausible human values",
         """The measurement lies outside the plausible human range d2gc accepts (ctx.min..ctx.max,
         in ctx.unit). Zero and negative values are always refused. Values this far off are
         usually a unit mistake (metres or inches instead of centimetres) or a swapped
         measurement.""",
         "Check the unit (centimetres, degrees) and which measurement the value belongs to."),
    code("body-inconsistent", "error", "Body measurements contradict each other",
         """Two or more measurements cannot belong to one body: a part larger than the whole
         (waist_back_width >= waist), or a derived length that is not positive (the leg
         length height - head_l - waist_line - hips_line). ctx names the measurements.""",
         "Check the measurements named in ctx.measurements."),
    code("body-derived-ignored", "warning", "Derived body value given in the file",
         """Values starting with `_` are derived from the measurements by GarmentCode's formulas
         and are always recomputed; the value in the file is ignored. ctx.effective is the
         recomputed value.""",
         "Remove the derived value from the file."),
)
