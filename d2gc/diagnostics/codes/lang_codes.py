"""Codes for garment programs: syntax, imports, static checks, evaluation limits, geometry."""

from d2gc.diagnostics.codes import code

CODES = (
    # --- reading and importing ---------------------------------------------------------
    code("syntax-error", "error", "The program does not parse",
         """The parser met text that cannot continue the program at this point. The message
         says what was found and what would have been accepted (ctx.expected); ctx.context
         shows the line with a caret under the problem. A mistake can be noticed a little
         after it was made (an unclosed brace is noticed at the end of the file).""",
         "Fix the text at the caret; docs/language.md has the grammar."),
    code("program-too-large", "error", "The program file is too large",
         """Garment programs are small; a file over ctx.max characters is refused before
         parsing so that a runaway generator cannot exhaust memory.""",
         "Split the program into several library files."),
    code("program-too-deep", "error", "The program nests too deeply",
         """An expression or block nests deeper than the parser allows (ctx.max levels: each term
         of a sum, each `if` inside another, each block inside a block is a level; a call inside
         a call's arguments is two). Library programs nest under 40 levels; the limit keeps a
         generated program from exhausting the stack of the parser, checker or evaluator.""",
         "Name intermediate values with `let`, or use `sum(...)` over a list instead of a long `+` chain."),
    code("import-outside-library", "error", "Import leaves the library",
         """An import may name only files inside the library roots (the built-in library and
         the folders given with --library). Absolute paths, `..` components and links that
         lead outside are refused, so that a program cannot read arbitrary files.""",
         "Import a library file by its path relative to a library root, e.g. \"bands.d2g\"."),
    code("import-not-found", "error", "Imported file not found",
         """No library root holds the imported path. ctx.candidates lists library files
         with similar names.""",
         "Check the path against the library's files."),
    code("import-path-invalid", "error", "The import path is not a file name",
         """The imported path holds a control character (a NUL byte, a newline) or is longer than a
         file system allows (a component over ctx.max bytes, or the whole path over 1024 bytes).
         No file can have such a name, so d2gc refuses it before asking the file system.""",
         "Import a library file by its real name, e.g. \"bands.d2g\"."),
    code("import-cycle", "error", "Files import each other in a cycle",
         """A file imports itself, directly or through other files. Imports must form a
         tree so that every name has one definition.""",
         "Move the shared definitions into a file both can import."),
    code("duplicate-definition", "error", "A name is defined twice",
         """Two definitions in the same scope (file, block, parameter list) use the same
         name; the second would silently hide the first.""",
         "Rename one of them."),
    # --- names and types ---------------------------------------------------------------
    code("unknown-name", "error", "Unknown name",
         """The name is not a parameter, a `let`, a constant, a function, a panel or component
         builder, an import alias or a built-in. ctx.candidates lists close names.""",
         "Check the spelling, or define the name before using it."),
    code("unknown-design-parameter", "error", "Unknown design parameter",
         """`design.a.b` must name one of the 122 design parameters (or one of its groups).
         Groups with a hyphen in GarmentCode (flare-skirt) are written with an underscore
         (design.flare_skirt.suns).""",
         "Check the spelling; `d2gc schema design` lists every parameter."),
    code("unknown-measurement", "error", "Unknown body measurement",
         """`body.x` must name one of the 26 body measurements or the 7 derived values
         (those start with an underscore: body._waist_level).""",
         "Check the spelling; `d2gc schema body` lists every measurement."),
    code("unknown-member", "error", "Unknown member",
         """The value has no member of that name: a point has x and y, a component has the
         `let` bindings and interfaces of its body, a panel its interfaces and edges.""",
         "Check the spelling against the members the component or panel defines."),
    code("unknown-type", "error", "Unknown type name",
         """Types are length, angle, ratio, count, bool, text, point, vec3, edge, panel,
         interface, component, list types [T] and optional types T?.""",
         "Use one of the language's type names (docs/language.md lists them)."),
    code("unit-mismatch", "error", "Quantities of different units combined",
         """Lengths (cm), angles (deg), ratios and counts are different quantities: a length
         plus an angle, or a length compared with a ratio, has no meaning. Multiplying a
         length by a ratio or a count gives a length; dividing two lengths gives a ratio.
         ctx.left and ctx.right are the two types.""",
         "Convert one side (e.g. multiply a ratio by a length), or fix the operand."),
    code("type-mismatch", "error", "Value of the wrong type",
         """The value's type does not fit where it is used: an argument of the wrong kind, a
         condition that is not a bool, a return value that does not match the declared type.
         ctx.expected and ctx.found are the types.""",
         "Pass a value of the type the message names."),
    code("wrong-arity", "error", "Wrong number of arguments",
         """A function, builder or built-in was called with too few or too many positional
         arguments (ctx.min..ctx.max), or with a keyword it does not take.""",
         "Call it with the parameters its definition lists."),
    code("match-not-exhaustive", "error", "A match does not cover every option",
         """A `match` over a select parameter must have an arm for every option (ctx.missing),
         including `none` for selects that may be null, or a final `_` arm. A match over a
         value whose options are not known needs a `_` arm.""",
         "Add an arm for each option the message lists, or a `_ => ...` arm."),
    code("match-unreachable-arm", "warning", "A match arm can never be taken",
         """The arm's pattern is not one of the select's options (ctx.allowed), or an earlier
         arm already covers it.""",
         "Remove the arm, or fix the option's spelling."),
    code("loop-unbounded", "error", "Loop not provably bounded",
         """A `for i in a..b` loop must have bounds the checker can bound from above before
         running: literal counts, constants, count parameters with a range (design
         parameters of type int) and arithmetic of those. ctx.max_iterations is the limit.""",
         "Bound the loop by a count design parameter or a constant, or use min(n, LIMIT)."),
    code("not-allowed-here", "error", "Operation not allowed in this context",
         """Functions (`fn`) are pure: they compute values and cannot make panels, place or
         stitch. Panel operations (outline, pivot) belong in a `panel` body, placement and
         stitching in a `component` body; `return` only in functions.""",
         "Move the operation into a panel or component body."),
    code("missing-return", "error", "Function without a return",
         """A function with a block body must end every path with `return value`.""",
         "Add `return ...` at the end of the function."),
    code("unused-definition", "warning", "Defined but never used",
         """A `let`, constant, function or import is never read. It may be a leftover or a
         misspelt use elsewhere.""",
         "Remove it, or use it."),
    code("panel-needs-name", "error", "Panel builder without a name parameter",
         """Every panel builder's first parameter is `name: text`: the panel's name in the
         pattern (e.g. \"skirt_front\").""",
         "Start the parameter list with `name: text`."),
    code("entry-not-found", "error", "The program has no entry component",
         """compile runs the component named ctx.entry (by default `Garment`) of the entry
         program; it has no parameters of its own and builds the whole garment.""",
         "Define `component Garment() { ... }` in the entry program."),
    # --- evaluation ----------------------------------------------------------------------
    code("eval-step-limit", "error", "Evaluation took too many steps",
         """Evaluation is bounded: a program may take at most ctx.max steps. Every expression
         evaluated is a step; a built-in call costs the size of its arguments (list items,
         panel edges) and, for curve fits, cuts and splits of curves, what its geometry costs
         (docs/language.md, "Limits"), charged before it runs. A real garment needs about ten
         thousand; hitting the limit means a loop or a recursion that does far more work than
         any pattern needs.""",
         "Reduce the loop bounds or the recursion."),
    code("eval-recursion-limit", "error", "Calls nest too deeply",
         """Function and builder calls may nest at most ctx.max levels; deeper nesting is a
         runaway recursion (a function that calls itself without reaching its base case).""",
         "Check the recursion's base case."),
    code("eval-size-limit", "error", "A value grew too large",
         """Lists, texts, loops, panels (edges), all panels' edges together and patterns (panels,
         stitches) have size limits (ctx.max; docs/language.md, "Limits") so that no program can
         exhaust memory. A list or text that would pass its limit is refused before it is made
         (ctx.size is the size it would have had).""",
         "Build fewer elements; real garments have tens of panels and hundreds of edges."),
    code("eval-number-limit", "error", "A number is too large",
         """Whole numbers lie strictly between -2**63 and 2**63 (ctx.max), and every number is
         finite: a literal that reads as infinity (1e999), a product of whole numbers past the
         limit, or a built-in whose result overflows (to_count(1e300), floor of infinity) stops
         the evaluation here, before any work is spent on a huge number.""",
         "Garment numbers are centimetres, degrees and small counts: look for a runaway product "
         "or a misplaced exponent."),
    code("eval-failed", "error", "The program reported a failure",
         """The program called fail(message): a combination of parameters it cannot build.
         The message is the program's own.""",
         "Change the design parameters named in the message."),
    code("eval-error", "error", "A value cannot be computed",
         """An operation got values it cannot work with at run time: a division by zero, the
         square root of a negative number, a list index out of range, a member of `none`,
         a number that is not finite.""",
         "Check the values flowing into the operation at this location."),
    code("geometry-error", "error", "Impossible geometry",
         """The geometry kernel could not carry out an operation with these values: an edge
         whose ends coincide, a dart wider than its sides allow, a cut that does not fit its
         edge, a loop that does not close. The location is the program text that asked for
         it.""",
         "Check the values that make this shape (ctx holds the kernel's numbers)."),
    code("outline-not-closed", "error", "Panel outline is not a closed chain",
         """A panel's outline lists its edges in order around the panel; each edge must start
         where the previous one ends and the last must end where the first starts
         (ctx.gap is the distance in cm).""",
         "Reorder the edges, reverse one of them, or add the missing edge."),
    code("panel-without-outline", "error", "Panel builder made no outline",
         """A panel body must call outline(...) exactly once with the edges of the panel.""",
         "Add outline(e1, e2, ...) to the panel body."),
    code("duplicate-panel-name", "error", "Two panels have the same name",
         """Panel names identify panels in the pattern and in stitches; two panels named
         ctx.name would overwrite each other (GarmentCode silently keeps one).""",
         "Give the panels different names (e.g. with a tag suffix)."),
    code("stitch-edge-missing", "error", "Stitch refers to an edge that is not in its panel",
         """An interface used in a stitch refers to an edge that is no longer part of its
         panel's outline (it was split or replaced after the interface was made), or to a
         panel that is not in the pattern.""",
         "Take the interface from the panel after the operation that changed its edges."),
    code("stitch-edge-twice", "error", "An edge is stitched twice",
         """The same edge takes part in two stitches (ctx.panel, ctx.edge); a seam joins each
         edge to exactly one other.""",
         "Remove one of the stitches, or split the edge into two."),
    code("interface-mismatch", "error", "Two interfaces cannot be matched",
         """Stitching two interfaces subdivides their edges so that their projected fractions
         line up (GarmentCode's interface matching); here that failed (one side is empty, or
         the projection could not place every boundary).""",
         "Check that both interfaces hold edges and that their ruffle factors are positive."),
)
