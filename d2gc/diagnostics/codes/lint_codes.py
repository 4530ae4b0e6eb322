"""Codes of library linting (`d2gc lint`): corners of the parameter space, components, designs."""

from d2gc.diagnostics.codes import code

CODES = (
    code("lint-corner-fails", "error", "The library fails at a corner of the parameter space",
         """`d2gc lint` compiles the library's entry program for every garment type it builds
         (a combination of meta.upper, meta.wb and meta.bottom) on the default design, then once
         more for every design parameter that compile reads, set to its minimum, its maximum,
         each option of a select and both values of a bool, one parameter at a time. This
         design (ctx.garment_type, ctx.param = ctx.value on the default design) gave an
         error: ctx.codes lists the codes, ctx.first is the first message, and the location is
         the place in the program that reported it. A parameter range that GarmentCode allows
         must compile, or be refused on purpose: by fail(...), by a design rule, or by an error
         that names the design parameters involved (ctx.params is empty here).""",
         "Compile that design (`d2gc compile`) to see every diagnostic; fix the program for that value, "
         "or make it refuse the value with fail(...) naming the parameter."),
    code("lint-component-corner-fails", "error", "A component fails at a corner of its own parameters",
         """Every component of the library whose parameters all have defaults is instantiated on
         its own (through a generated entry program) with each of its typed parameters at its
         corners: both values of a bool, and for a ratio or count whose default is a design
         parameter, that parameter's minimum and maximum (each option for a select), one
         parameter at a time. This instantiation (ctx.component, ctx.param = ctx.value) gave an
         error, listed in ctx.codes with the first message in ctx.first.""",
         "Call the component with that argument in a small program and fix what it reports."),
    code("lint-design-fails", "error", "A design file of the library does not compile",
         """Every design document found under the linted folder is compiled with the library's
         entry program and its body (its own `body:` section, else a body.yaml beside it, else
         the mean body). This one gave errors: ctx.codes lists them and ctx.first is the first
         message. The location is the design parameter the first error names, when it names
         one, else the top of the file.""",
         "Run `d2gc compile` on the file for every diagnostic, then fix the design or the library."),
    code("lint-garment-type-not-built", "info", "The library refuses a garment type on purpose",
         """The default design with this garment type (ctx.garment_type) stops at a fail(...) of
         the program (eval-failed) or at a design rule's error: it is not built, so its
         corners are not compiled. This is reported so that a reader sees what the lint did not
         cover; it does not fail the lint.""",
         "Nothing to do, unless the library should build this garment type."),
    code("lint-corner-refused", "info", "The program refuses a corner of the parameter space on purpose",
         """At this corner (ctx.garment_type, ctx.param = ctx.value on the default design) the
         program stopped at a fail(...) (eval-failed), a design rule refused the combination
         (design-empty ...), or an error named the design parameters that cannot be built
         together (garment-too-long ...), with the message in ctx.first. The lint does not fail for it; the refusal should name
         the parameter and, where one exists, a value that works.""",
         "Nothing to do if the refusal is intended; otherwise make the program build that value."),
    code("lint-corner-known-infeasible", "info", "A corner the library declares infeasible, as in GarmentCode",
         """The library's lint configuration (`lint.yaml` at the top of the linted folder, key
         `known_infeasible`) declares that this corner (ctx.param = ctx.value on the default
         design) cannot give a valid pattern, with the reason (ctx.reason) and, where known,
         GarmentCode's own outcome there (ctx.garmentcode): GarmentCode builds the same
         self-intersecting pattern, and no faithful clamp exists. The corner still compiles
         and still fails validation (`d2gc compile` reports the error); the lint reports it
         as this info instead of lint-corner-fails, but only while the failure is the declared
         one: every error code must be in the entry's `codes` and every failing panel in its
         `panels` (when the entry lists panels), so any other failure at the same corner is
         still an error. ctx.garment_type, ctx.codes and ctx.panels tell what failed, ctx.at
         where in the program.""",
         "Nothing to do; to build this corner, make the program avoid or clamp the geometry and remove "
         "the entry."),
    code("lint-known-infeasible-stale", "warning", "A declared infeasible corner now builds",
         """An entry of the library's `lint.yaml` (`known_infeasible`) declares a corner
         (ctx.param = ctx.value) infeasible, but every compile of that corner in this lint gave a
         valid pattern, or failed in a way the entry does not declare (reported separately as
         lint-corner-fails). The entry hides nothing now and would hide a future failure of
         that corner: remove it or correct it.""",
         "Remove the entry from lint.yaml (or correct its codes and panels)."),
    code("lint-config-invalid", "error", "The library's lint configuration is malformed",
         """`lint.yaml` at the top of a linted folder configures the lint of that library. Its one
         key, `known_infeasible`, is a list of entries, each a mapping with `param` (a design
         parameter), `value` (one of that parameter's corners: its minimum or maximum, an
         option, true or false), `codes` (a non-empty list of registered diagnostic codes),
         `reason` (a non-empty text saying why no pattern can be built there), and optionally
         `panels` (the panel names the failure may involve) and `garmentcode` (what GarmentCode
         itself does at that corner). This entry or key (the location and ctx.pointer) is not
         like that, so it is ignored; a corner it meant to declare is reported as an error.""",
         "Fix the entry as the message says."),
    code("lint-no-entry", "warning", "The folder has programs but no entry program",
         """The corners of the parameter space are compiled through the library's entry program,
         `garment.d2g` with its component `Garment`, at the top of the linted folder. The folder
         has garment programs but no such file, so only the programs' static checks and the
         component corners ran.""",
         "Add a garment.d2g with `component Garment()` at the top of the folder, or lint the folder that has it."),
    code("lint-nothing-found", "warning", "The folder holds nothing to lint",
         """The linted folder has no garment program (`*.d2g`) and no design or body document, so
         nothing was checked. A wrong path in a CI configuration usually causes this.""",
         "Give the folder of the garment library or of the example designs."),
)
