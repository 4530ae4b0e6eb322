"""Tools over the compiler: lint of garment libraries, pattern statistics, the design space
(sampling and classifying compiles, the fuzzer's core) and repair of designs that fail."""
