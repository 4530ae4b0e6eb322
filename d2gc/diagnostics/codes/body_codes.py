"""Codes for body measurement documents."""

from d2gc.diagnostics.codes import code

CODES = (
    code("body-missing-measurement", "error", "The body's height is missing",
         """A body needs its height: the measurements a body leaves out are estimated from the
         ones it gives (see body-estimated), and every estimate starts from the height, so it
         is the one measurement that cannot be left out. The diagnostic's context names it
         (`missing`) and gives the mean body's value (`defaults`).""",
         "Add `height: <cm>`, or leave the body out to use the default mean body."),
    code("body-estimated", "info", "Body measurements estimated from the ones given",
         """The body gives fewer than GarmentCode's 26 measurements (height at least), so the
         others were estimated: one of GarmentCode's mean bodies (mean_female, mean_all,
         mean_male, or a blend of two, whichever has the proportions closest to the
         measurements given; mean_all without such evidence) is scaled group by group to the
         given values. Lengths follow the height and the given lengths; each girth group
         (bust, waist, hips) follows its given members, else the other girths given, else the
         height (as its square root: weight grows about as height squared); shoulders and
         neck lie between height and bust; the arm pose and shoulder slope are the mean
         body's; the hip inclination follows (hips - waist) / hips_line. Given values are
         kept exactly; estimates are rounded to 0.1 and kept in the plausible range. The
         diagnostic's context lists the estimated measurements (`estimated`), their values
         (`values`), the measurements given (`given`) and the mean bodies' weights
         (`template`). An estimate is a statistical guess: measure what the garment depends
         on (girths for fitted garments, waist_line and hips_line for skirts and pants,
         arm_length for sleeves). `d2gc body FILE --complete` prints the completed body file
         with the estimates marked.""",
         "Measure and add the estimated measurements the garment depends on; "
         "`d2gc body FILE --complete` prints them."),
    code("body-implausible", "error", "Body measurement outside plausible human values",
         """The measurement lies outside the plausible human range d2gc accepts (the hint gives
         it, in centimetres or degrees). Zero and negative values are always refused. Values
         this far off are usually a unit mistake (metres or inches instead of centimetres) or
         a swapped measurement.""",
         "Check the unit (centimetres, degrees) and which measurement the value belongs to."),
    code("body-inconsistent", "error", "Body measurements contradict each other",
         """Two or more measurements cannot belong to one body: a part larger than the whole
         (waist_back_width >= waist, underbust >= bust), a back part outside 36 to 64 % of its
         girth (40 to 60 % for the hips; GarmentCode's bodies have 46 to 54 %), a front length
         over the bust (waist_over_bust_line) not longer than the back length (waist_line), or
         a leg length (height - head_l - waist_line - hips_line) of 20 cm or less. The message names the measurements, and says which of
         them were estimated rather than given (an estimate can only be as consistent as the
         measurements it comes from: give it too).""",
         "Check the measurements named in the message."),
    code("body-not-buildable", "error", "The garment cannot be drafted on these body proportions",
         """Every measurement lies inside its plausible range, but together they leave a part of
         the garment without room: a dart wider than the length it is drafted along, a side
         shorter than the dart it must hold. GarmentCode's drafts assume proportions near its
         mean bodies; far from them (a bust much larger than the waist-over-bust length, hips
         far larger than the waist) a construction has no solution. The message says which part
         failed, and ctx.measurements names the measurements it is drafted from.""",
         "Check the measurements the message names (a unit mistake, a swapped value); "
         "if they are right, the design's fit needs a pattern drafted for these proportions."),
    code("body-derived-ignored", "warning", "Derived body value given in the file",
         """Values starting with `_` are derived from the measurements by GarmentCode's formulas
         and are always recomputed; the value in the file is ignored. ctx.effective is the
         recomputed value.""",
         "Remove the derived value from the file."),
)
