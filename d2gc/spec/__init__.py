"""What d2gc reads: the design parameters and body measurements (tables, safe loading, readers,
schemas, the design rules, Hypothesis strategies) and the garment language's front end (the
grammar, the parser and the syntax tree)."""
