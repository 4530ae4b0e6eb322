"""The garment language's front end: the grammar (``grammar.lark``), the parser to the syntax
tree, the module loader (imports, the built-in library) and the static checker (names, types
and units, exhaustive matches, bounded loops)."""
