"""The garment language's front end: the grammar (``grammar.lark``), the parser to the syntax
tree, the module loader (imports, the built-in library), the prelude (what a program names
without defining it: the design's paths, the built-ins' signatures) and the static checker
(names, types and units, exhaustive matches, bounded loops)."""
