"""Running checked garment programs: the evaluator, the runtime values, the built-in functions
(one registry, :mod:`.builtins`) and the geometry kernel they share."""
