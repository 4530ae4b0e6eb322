"""The compiler: check -> evaluate -> lower -> validate -> emit, over the pattern IR."""
