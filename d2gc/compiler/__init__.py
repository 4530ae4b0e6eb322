"""The compiler: check -> evaluate -> lower -> validate -> emit, over the pattern IR; with the
geometry kernel, the built-ins, GarmentCode JSON and the repair hints for failed compiles."""
