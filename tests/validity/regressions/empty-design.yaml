# Written by hand: no upper garment, no waistband, no bottom. Must be refused with an error
# that names meta.upper, meta.wb and meta.bottom (design-empty), not an unexplained
# pattern-empty from the compiler.
# gap: pattern-empty names no parameter; design-empty (naming meta.upper, meta.wb, meta.bottom) is only a warning
design:
  meta:
    upper: null
    wb: null
    bottom: null
