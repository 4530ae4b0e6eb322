"""Codes for sewing patterns: reading GarmentCode JSON, validating the pattern IR, writing outputs."""

from d2gc.diagnostics.codes import code

_READ = (
    code("pattern-not-object", "error", "Not a GarmentCode pattern file",
         """A GarmentCode specification file is a JSON object with a top-level `pattern` object
         holding `panels` (an object of panel name -> panel) and `stitches` (a list). This
         document is not shaped like that at the place shown.""",
         "Give a `<name>_specification.json` file written by GarmentCode or d2gc."),
    code("pattern-missing-key", "error", "A required key of the pattern file is missing",
         """A key the GarmentCode format requires (ctx.key) is absent from the object at the
         location shown: panels need `translation`, `rotation`, `vertices` and `edges`, edges
         need `endpoints`, stitch sides need `panel` and `edge`, curvatures need `type` and
         `params`.""",
         "Add the key the message names."),
    code("pattern-wrong-type", "error", "A value of the pattern file has the wrong type or shape",
         """The value at the location shown is not what the GarmentCode format puts there
         (ctx.expected): for example a 3D translation that does not have three numbers, a
         vertex that is not [x, y], an edge endpoint that is not a whole number, or a label
         that is not a string.""",
         "Write the value in the form the message names."),
    code("pattern-not-finite", "error", "A number in the pattern is NaN or infinite",
         """Coordinates, angles and curvature parameters must be finite numbers. NaN or
         infinity usually comes from a division by zero while the pattern was constructed
         (GarmentCode writes NaN as the bare word NaN, which is not JSON). Such a pattern
         is never written, even with --allow-invalid.""",
         "Find where the pattern's construction divided by zero (often a zero-length edge)."),
    code("pattern-too-large", "error", "A coordinate of the pattern is beyond 100 m",
         """A vertex or a panel translation lies more than 10,000 cm (100 m) from the origin:
         far beyond any garment, and so large that the layout, the meshing and the checks
         lose their precision (a 1e300 cm outline overflows). It usually comes from a unit
         mistake or a runaway computation in the garment program (a value multiplied instead
         of added). ctx.vertices lists the vertices, ctx.value the largest coordinate and
         ctx.max the bound. Such a pattern is never written, even with --allow-invalid.""",
         "Find where the program computes such a coordinate (the panel's source line)."),
    code("pattern-unknown-key", "warning", "Unknown key in the pattern file is ignored",
         """The key (ctx.key) is not part of GarmentCode's specification format; it is ignored on
         reading and not written back.""",
         "Remove the key, or check its spelling against the GarmentCode format."),
    code("pattern-curvature-unknown", "error", "Unknown edge curvature type",
         """An edge's curvature `type` must be `quadratic`, `cubic` or `circle` (GarmentCode's
         relative encodings); a straight edge has no `curvature` key. ctx.allowed lists them.""",
         "Use `quadratic`, `cubic` or `circle`, or remove `curvature` for a straight edge."),
    code("pattern-properties-unsupported", "error", "Pattern properties d2gc cannot read",
         """d2gc reads patterns in GarmentCode v2's encoding: curvature_coords `relative`,
         normalize_panel_translation false, units_in_meter 100 (centimetres). The file declares
         another value (ctx.key, ctx.value), so its numbers would be misread.""",
         "Re-export the pattern with GarmentCode v2, which always writes these properties."),
    code("pattern-stitch-shape", "error", "A stitch is not [side, side] or [side, side, \"right_wrong\"]",
         """Each stitch is a list of two sides ({"panel": NAME, "edge": K}), optionally followed
         by the string "right_wrong" (start meets start instead of start meets end).""",
         "Write the stitch as [{\"panel\": A, \"edge\": i}, {\"panel\": B, \"edge\": j}]."),
    code("pattern-panel-order-mismatch", "warning", "panel_order does not list the panels",
         """The file's `panel_order` is not a permutation of the panel names (ctx.missing,
         ctx.extra). d2gc ignores the stored order and recomputes it with GarmentCode's rule when
         it writes the pattern.""",
         "Remove panel_order; it is recomputed on writing."),
    code("pattern-marked-invalid", "warning", "The file was written from an invalid pattern",
         """d2gc wrote this file with --allow-invalid although the pattern failed validation; the
         top-level `d2gc` marker says so. Its geometry is likely to be broken (self-intersecting
         panels, mismatched stitches).""",
         "Fix the design or program that made it, and write it again without --allow-invalid."),
)

_PANEL = (
    code("pattern-empty", "error", "The pattern has no panels",
         """A sewing pattern needs at least one panel. An empty pattern usually means every
         garment component was switched off in the design.""",
         "Enable a garment component (upper, waistband or bottom) in the design."),
    code("pattern-duplicate-panel", "error", "Two panels share a name",
         """Panel names are keys in GarmentCode's JSON and stitches refer to panels by name, so
         each name (ctx.panel) must be unique.""",
         "Rename one of the panels."),
    code("pattern-panel-too-few-edges", "error", "A panel has fewer than two edges",
         """A panel is a closed loop of edges: at least two (two curved edges can enclose an
         area) and, with straight edges only, at least three. ctx.edges is the count.""",
         "Give the panel a closed outline."),
    code("pattern-vertex-index", "error", "An edge endpoint is not a vertex of the panel",
         """Edge ctx.edge of panel ctx.panel names vertex ctx.value, but the panel has only
         ctx.vertices vertices (indices 0..ctx.vertices-1).""",
         "Use an index of an existing vertex."),
    code("pattern-loop-broken", "error", "The panel's edges do not form one closed loop",
         """Edge k must start where edge k-1 ends, and the last edge must end where the first
         starts (GarmentCode's edge loop). Here edge ctx.edge starts at vertex ctx.value but
         the edge before it ends at vertex ctx.expected.""",
         "Reorder or reconnect the edges so that each starts where the previous one ends."),
    code("pattern-vertex-unused", "warning", "A vertex is not used by any edge",
         """Vertex ctx.vertex of panel ctx.panel is not an endpoint of any edge. GarmentCode never
         writes unused vertices; it is harmless but suggests a construction mistake.""",
         "Remove the vertex."),
    code("pattern-edge-degenerate", "error", "An edge has zero length",
         """The edge's start and end coincide (same vertex, or vertices closer than ctx.min cm in
         both coordinates, GarmentCode's own assertion "Start and end of an edge should
         differ"). A zero-length edge cannot be sewn or simulated.""",
         "Remove the edge, or check the measurement or parameter that made it zero."),
    code("pattern-curvature-invalid", "error", "An edge's curvature parameters are unusable",
         """The curvature cannot be drawn: a circle with a radius that is not positive, or a
         radius smaller than half the chord (ctx.value < ctx.min cm; GarmentCode would silently
         enlarge it), or non-finite control points.""",
         "Check the construction of the curve; an arc needs radius >= chord / 2."),
    code("pattern-self-intersection", "error", "A panel outline crosses itself",
         """Two edges of the panel (ctx.edges; the same index twice for an edge that crosses
         itself) intersect other than at their shared vertex, near ctx.point (panel cm). Curves
         are sampled finely (ctx.samples points per curved edge), which is at least as
         sensitive as GarmentCode's own check (10-segment polylines). Such a panel cannot be
         cut from fabric, and GarmentCode marks the design as failed.""",
         "Change the parameters that shape these edges (lengths, widths, dart depths, curve bulges)."),
    code("pattern-corner-fold", "warning", "Two consecutive edges cross near their corner",
         """Edges ctx.edges meet at a corner, and one of them (a curve) leaves the corner on the
         wrong side of the other and crosses it again near ctx.point: the outline folds over
         itself in a small loop next to the corner. GarmentCode's own check (10-segment
         polylines) is too coarse to see such folds and accepts the pattern (2 of the 492 valid
         corpus patterns have one), so this is a warning; a crossing GarmentCode would see, or
         one between edges that are not neighbours, is the error pattern-self-intersection.""",
         "Reduce the curve's bulge near the corner, or the angle between the two edges."),
    code("pattern-panel-area-zero", "error", "A panel encloses no area",
         """The panel's outline encloses less than ctx.min cm^2 (ctx.value): all its vertices lie
         on a line or the outline folds back on itself.""",
         "Check the panel's width and length parameters."),
    code("pattern-winding-inward", "warning", "A panel outline runs clockwise seen from outside",
         """GarmentCode does not fix the sense of a panel's edge loop in its own frame (about half
         of its panels run clockwise there), but in every valid GarmentCode pattern the loop runs
         counter-clockwise seen from outside the body: the oriented normal R·(0, 0, sign(area))
         (R the panel rotation, area the signed area in the panel frame, y up) points away from
         the body's vertical axis (world x = z = 0). Here it points towards it (ctx.value is the
         cosine), so the simulator would place the panel with its wrong side out.""",
         "Reverse the panel's edge loop (and its curves), or mirror the panel."),
    code("pattern-rotation-range", "warning", "A panel rotation is outside GarmentCode's Euler ranges",
         """GarmentCode writes rotations as intrinsic XYZ Euler angles with the first and last in
         [-180, 180] and the middle one in [-90, 90] (ctx.value). d2gc rewrites the rotation
         into that range on output; the placement in 3D is unchanged.""",
         "None needed; produce canonical Euler angles to avoid the rewrite."),
)

_STITCH = (
    code("pattern-stitch-unknown-panel", "error", "A stitch names a panel that does not exist",
         """A stitch side refers to panel ctx.panel, which is not in the pattern.""",
         "Use the name of an existing panel."),
    code("pattern-stitch-edge-index", "error", "A stitch names an edge the panel does not have",
         """A stitch side refers to edge ctx.edge of panel ctx.panel, which has only ctx.edges
         edges.""",
         "Use an edge index the panel has: from 0 to its number of edges minus one."),
    code("pattern-stitch-same-edge", "error", "A stitch sews an edge to itself",
         """Both sides of the stitch name the same edge (ctx.panel, ctx.edge).""",
         "Stitch the edge to an edge of another panel, or to another edge of the same panel."),
    code("pattern-edge-multiply-stitched", "error", "An edge is in more than one stitch",
         """GarmentCode sews an edge to exactly one other edge; here edge ctx.edge of panel
         ctx.panel appears in stitches ctx.stitches. Split the edge (subdivide the interface)
         to sew it to several edges.""",
         "Subdivide the edge so that each part is in one stitch."),
    code("pattern-stitch-length-mismatch", "error", "Stitched edges differ in length beyond gathering",
         """GarmentCode does not encode gathering: when two stitched edges differ in length the
         longer one is gathered onto the shorter. The ratio here (ctx.value) is ctx.max or more.
         Ratios of 3 and more are beyond the fullest gathers of sewing practice (3:1) and are
         nearly always a mistake; the drape does not simulate them.""",
         "Check which edges the stitch connects, and the lengths that made them."),
    code("pattern-stitch-gathered", "warning", "A stitch gathers strongly",
         """The longer stitched edge is ctx.value times the shorter one (above ctx.max, the
         largest ratio in GarmentCode's own corpus of valid patterns is about 2.6 and nearly all
         are below 2). It will be gathered; intended ruffles do this, a wrong stitch does too.""",
         "If the gathering is not intended, check the stitched edges' lengths."),
    code("pattern-stitch-twisted", "warning", "A stitch is placed twisted in 3D",
         """The stitch says which ends meet (start to end by default, start to start with
         right_wrong), but in the panels' initial 3D placement the other pairing is much closer
         (ctx.value cm of summed end distance against ctx.expected cm). The simulator would
         twist the seam, which often tangles the cloth.""",
         "Reverse one of the two edges' direction, or toggle right_wrong."),
)

_WRITE = (
    code("output-invalid-pattern", "error", "Refusing to write an invalid pattern",
         """The pattern failed validation (the errors are listed beside this one), so no output
         was written. With allow-invalid d2gc writes it anyway and marks the JSON with a
         top-level `"d2gc": {"valid": false}` object, which GarmentCode's loader ignores.""",
         "Fix the listed errors, or pass --allow-invalid to write the pattern for inspection."),
    code("output-overwrites-input", "error", "An output file would overwrite an input file",
         """The output path (ctx.path) is one of the inputs the pattern was made from; d2gc never
         overwrites its inputs.""",
         "Write to another folder or under another pattern name."),
    code("output-format-unknown", "error", "Unknown output format",
         """The requested output format (ctx.value) is not one d2gc can write; ctx.allowed lists
         them.""",
         "Use one of the formats the message lists."),
    code("output-path-refused", "error", "An output path is not safe to write",
         """The output would land outside the output folder (a `..` in a name, a link to a folder
         elsewhere), go through a linked folder, or replace something that is not a regular file
         (a folder, a device such as /dev/null, a pipe, a link). d2gc writes regular files inside
         the folder it was given, and nothing else (docs/security.md).""",
         "Give an output folder or file of your own; leave -o out to print to standard output."),
    code("output-format-unavailable", "error", "An output format needs a library that is not installed",
         """The requested output format (ctx.value) is drawn with a library of one of d2gc's
         optional extras (ctx.extra), which this installation lacks (ctx.missing); nothing was
         written.""",
         "Install the extra the message names (pip install \"d2gc[print]\" for pdf), or leave the format out."),
    code("output-write-failed", "error", "An output file could not be written",
         """The operating system refused to create or replace the file (ctx.path): permissions,
         a full disk, or a file where a folder was expected. Nothing was left half-written.""",
         "Check that the output folder exists and is writable."),
)

CODES = _READ + _PANEL + _STITCH + _WRITE
