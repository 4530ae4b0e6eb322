"""The built-in functions of the garment language: one registry, rows by area.

:mod:`.registry` holds the table (``REGISTRY``: name -> signature and implementation) and the
``@builtin(...)`` decorator that adds a row. The rows are in :mod:`.core` (numbers, lists,
points, edges, panel and component operations), :mod:`.bottoms`, :mod:`.sleeves`,
:mod:`.upper` and :mod:`.garment` (whole-garment checks: reject, warn, fact, fmt). Importing
this package loads every row, so ``REGISTRY`` here is complete.
"""

from __future__ import annotations

from d2gc.runtime.builtins import bottoms, core, garment, sleeves, upper  # noqa: F401  (each registers its rows)
from d2gc.runtime.builtins.registry import REGISTRY, Builtin, BuiltinError, BuiltinLimit, ProgramFailure
from d2gc.runtime.geometry import GeometryError

__all__ = ["REGISTRY", "Builtin", "BuiltinError", "BuiltinLimit", "ProgramFailure", "GeometryError"]
