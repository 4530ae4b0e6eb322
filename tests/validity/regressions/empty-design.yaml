# Written by hand: no upper garment, no waistband, no bottom. Must be refused with an error
# that names meta.upper, meta.wb and meta.bottom (design-empty), not an unexplained
# pattern-empty from the compiler.
design:
  meta:
    upper: null
    wb: null
    bottom: null
