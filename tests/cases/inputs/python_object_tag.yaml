design:
  meta:
    upper: !!python/object/apply:os.system ["echo pwned"]
