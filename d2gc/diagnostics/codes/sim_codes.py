"""Codes of the drape (d2gc.sim): meshing, bodies, the simulator, and every failure reason."""

from d2gc.diagnostics.codes import code

CODES = (
    code("drape-meshing-failed", "error", "A panel cannot be meshed",
         """The panel's outline crosses itself, encloses no area, or has a corner so sharp that
         its boundary segments could not be recovered even after refining the edges around it.
         ctx.panel names the panel, ctx.reason says which.""",
         "Check the panel's outline in the SVG output (`d2gc compile ... --svg`); fix the crossing edges."),
    code("drape-mesh-too-large", "error", "The drape's mesh would be too large",
         """At the resolution asked for, the pattern's mesh would have more vertices than the drape
         simulates (ctx.max; ctx.estimate is the count it would have), or one panel's outline
         more boundary vertices than it meshes. The estimate is made before meshing, from the
         panels' areas and outline lengths, so a huge panel or a tiny --resolution is refused in
         milliseconds instead of exhausting memory.""",
         "Drape at a coarser --resolution (1 cm is the default; 2 to 4 cm for a quick look)."),
    code("drape-body-unreadable", "error", "The body mesh cannot be used",
         """The body file is not an OBJ or ASCII PLY, has no usable triangles, or its height is not
         a human height in metres with Y up (the drape expects GarmentCode's body convention).""",
         "Give an OBJ/PLY in metres, Y up, front towards +Z, or leave --body out."),
    code("drape-simulator-missing", "error", "The cloth simulator is not installed",
         """The drape runs on the `newton` cloth solvers built on NVIDIA Warp (`warp-lang`); one of
         them cannot be imported. ctx.missing is the import error.""",
         "pip install warp-lang==1.19.0 newton==1.8.0"),
    code("drape-body-fit-missing", "error", "Fitting a body to measurements needs the fit extra",
         """A body given as measurements (YAML/JSON, with --body, or a design drafted for a body
         other than the mean one) is draped on anny fitted to them, and anny and torch are d2gc's
         optional `fit` extra, which is not installed. ctx.missing is the import error. A body
         mesh (OBJ/PLY) needs no fitting.""",
         'pip install -e ".[fit]" in a d2gc checkout (pip install "d2gc[fit]" from a package), '
         "or give --body a body mesh (OBJ/PLY)"),
    code("drape-render-unavailable", "warning", "No pictures: no headless OpenGL",
         """The PNG views are rendered with moderngl on an EGL context (Mesa on machines without a
         GPU). It could not be created, so the meshes and the report were written without pictures.""",
         "pip install moderngl; on Debian/Ubuntu apt-get install libegl1 libgl1-mesa-dri"),
    code("drape-explosion", "error", "The simulation exploded",
         """A vertex position became NaN or left a 10 m box around the body: the solver diverged,
         usually because a seam pulls two far-apart edges with a huge initial gap, or because of
         degenerate triangles. The mesh of the last finite frame is written.""",
         "Look at the stitches of the panels that fly off; check panel placement (translation/rotation)."),
    code("drape-timeout", "error", "The simulation ran past its time limit",
         """The drape took longer than the wall-clock limit (ctx.frames frames done). Nothing is
         wrong with the garment as far as it was simulated.""",
         "Use a coarser --resolution, --device cuda, or a longer limit."),
    code("drape-penetration", "error", "The garment penetrates the body",
         """After draping, more than 1 % of the cloth vertices lie over 5 mm inside the body
         (ctx.inside_fraction), or more than 1 % of cloth edges pass through it
         (ctx.body_crossing_fraction), or the body comes out through one patch of cloth: the
         cloth edges of one poke have more than 1.5 cm of their length inside the body
         (ctx.body_poke_max_m; a grey spot on the cloth in the pictures), or more than 5 % of
         seams run through it (ctx.seam_crossing_fraction), or a panel was placed inside the body
         (more than 15 % of one panel's vertices start over 5 cm deep in it,
         ctx.placed_inside_fraction). Typical causes: a panel placed inside the body, a stitch
         joining edges on opposite sides of the body (the seam cannot close around it), or cloth
         pulled tight over a shoulder or an arm at a coarse --resolution.""",
         "Check the stitches and the panel translation of the parts that are inside the body; "
         "a poke at a coarse --resolution (the body between cloth vertices) goes at a finer one."),
    code("drape-self-intersection", "error", "The garment intersects itself",
         """More than 0.5 % of the cloth edges cross a cloth triangle they do not belong to
         (ctx.self_crossing_fraction): fabric passes through fabric, typically from a twisted
         stitch (the edge orientation of a seam is reversed) or a panel folded through another.""",
         "Check the orientation of the stitches (which edge end meets which) of the crossed panels."),
    code("drape-slid-off", "error", "The garment slid off the body",
         """The garment as a whole (its median vertex, ctx.median_drop_m) or the lines it hangs
         from (its waist, collar or strapless top: ctx.held_drop_m) dropped more than 10 cm during
         the drape (ctx.top_drop_m is the drop of its top): the garment is too wide to hold on the
         body (a waist far larger than the body's) or it is not attached at a waist or neckline.""",
         "Check the waist/neck circumference of the pattern against the body measurements."),
    code("drape-seam-open", "error", "Seams did not close",
         """More than 5 % of the seam vertex pairs are still farther than 2 cm apart at the end
         (ctx.seam_open_fraction, ctx.seam_gap_max_m), or a stitch has a slit: over more than
         4 cm of the stitched edge its two sides lie more than 7 mm apart (ctx.seam_slit_max_m,
         the longest; a white line or wedge in the pictures). The stitched edges cannot meet,
         because they are far too different in length or the body is between them, or the cloth
         pulls a seam open harder than the seam holds it: at a coarse --resolution the seams are
         soft, so that they do not pull the cloth through the body.""",
         "Check the lengths of the stitched edges and which edges the stitches join; "
         "drape at a finer --resolution."),
    code("drape-not-settled", "error", "The garment did not settle",
         """The frame cap was reached while more than 1.5 % of the vertices still moved more than
         0.03 cm per frame (ctx.moving_fraction): the garment keeps sliding or flapping.""",
         "Raise the frame cap, or look for a seam under strain."),
)
