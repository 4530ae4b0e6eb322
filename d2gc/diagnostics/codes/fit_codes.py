"""Codes of the physics-based edit (``d2gc fit``): loosening a design where its drape is tight."""

from d2gc.diagnostics.codes import code

CODES = (
    code("fit-nothing-tight", "info", "No panel of the drape is tight",
         """On every panel of the drape, the pressure over 1 % of its area (pressure_p99) and the
         strain over 5 % of it (strain_p95) lie below the fit's thresholds (d2gc/agents/fit.py,
         Tightness), so no parameter was changed. ctx.score_pa is the largest pressure_p99.""",
         "Nothing to do; `d2gc drape` shows the pressure and strain of each panel."),
    code("fit-nothing-to-loosen", "warning", "The tight panels have no width parameter left to raise",
         """The panels named (ctx.panels) are tight, but none of the parameters that set their width
         (the fit's panel table) is read by this garment, or all of them are at the loose end of
         their range already. The design is kept as it was.""",
         "Loosen the garment by hand (another garment type, a slit, a larger waistband factor)."),
    code("fit-not-improved", "warning", "Loosening did not lower the contact pressure",
         """The parameters named (ctx.params) were moved towards their loose end and the design was
         compiled and draped again, but its contact pressure (the largest pressure_p99 of its panels,
         ctx.before_pa and ctx.after_pa) did not go down, or the loosened design did not compile.
         The design is kept as it was.""",
         "Try a finer --resolution, or loosen the garment by hand."),
)
