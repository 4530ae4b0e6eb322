"""The drape: panels meshed, sewn and draped on a body with newton (Warp), checked, mapped, pictured.

Pure API: ``drape(pattern, body_mesh, DrapeOptions(...)) -> DrapeResult``; files with
``write_drape``. Bodies: ``read_body_mesh`` (OBJ/PLY) or
:func:`d2gc.sim.fitted_body.fitted_body` (anny fitted to the measurements). newton, warp, anny and moderngl are imported only when
they are needed, so this package imports without them. See docs/drape.md.
"""

import importlib

# name -> the module that defines it; loaded on first use, so that ``import d2gc.sim.defaults``
# (the command line's help) does not load numpy, scipy and shapely
_EXPORTS = {
    "BodyMesh": "bodymesh", "BodyMeshError": "bodymesh", "measure_body": "bodymesh", "read_body_mesh": "bodymesh",
    "DrapeOptions": "drape", "DrapeResult": "drape", "drape": "drape", "write_drape": "drape",
    "GarmentMesh": "mesh", "MeshingError": "mesh", "mesh_pattern": "mesh",
    "SimOptions": "solver",
}


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module 'd2gc.sim' has no attribute {name!r}")
    return getattr(importlib.import_module(f"d2gc.sim.{_EXPORTS[name]}"), name)

__all__ = [
    "BodyMesh", "BodyMeshError", "DrapeOptions", "DrapeResult", "GarmentMesh", "MeshingError", "SimOptions",
    "drape", "measure_body", "mesh_pattern", "read_body_mesh", "write_drape",
]
