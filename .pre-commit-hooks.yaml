# d2gc as a pre-commit hook (https://pre-commit.com). In another repository's
# .pre-commit-config.yaml:
#
#   repos:
#     - repo: <this repository's URL>
#       rev: <a tag or commit>
#       hooks:
#         - id: d2gc-validate
#           files: ^designs/          # narrow to where the design and body files live
#         - id: d2gc-check
#         - id: d2gc-lint
#           args: [garments/]         # the garment library folder(s) to lint
#
# Exit codes: 0 clean (warnings allowed), 1 errors found, 2 usage or I/O error.

- id: d2gc-validate
  name: d2gc validate (design and body files)
  description: Check GarmentCode design and body files (YAML or JSON) against the 122 design parameters and the body measurements.
  entry: d2gc validate
  language: python
  types_or: [yaml, json]
  # Files that are neither designs nor bodies are refused (document-kind-unknown); set
  # `files:` in your configuration to the folders that hold designs and bodies.
  files: (^|/)(designs?|bodies|examples)/

- id: d2gc-check
  name: d2gc check (garment programs)
  description: Static checks of garment programs (*.d2g) - syntax, names, types and units, bounded loops.
  entry: d2gc check
  language: python
  files: \.d2g$

- id: d2gc-lint
  name: d2gc lint (garment library)
  description: Lint garment library folders - programs, every garment type at its parameter corners, and every design in the folder compiles.
  entry: d2gc lint
  language: python
  # The folders to lint are required in `args:` (e.g. args: [garments/, examples/]); without
  # them the hook stops with a usage error (exit 2). It runs whenever a program, design or
  # body file changes.
  pass_filenames: false
  files: \.(d2g|ya?ml|json)$
