"""The drape: panels meshed, sewn and draped on a body with newton (Warp), checked, mapped, pictured.

Pure API: ``drape(pattern, body_mesh, DrapeOptions(...)) -> DrapeResult``; files with
``write_drape``. Bodies: ``read_body_mesh`` (OBJ/PLY) or
:func:`d2gc.sim.fitted_body.fitted_body` (anny fitted to the measurements). newton, warp, anny and moderngl are imported only when
they are needed, so this package imports without them. See docs/drape.md.
"""

from d2gc.sim.bodymesh import BodyMesh, BodyMeshError, measure_body, read_body_mesh
from d2gc.sim.drape import DrapeOptions, DrapeResult, drape, write_drape
from d2gc.sim.mesh import GarmentMesh, MeshingError, mesh_pattern
from d2gc.sim.solver import SimOptions

__all__ = [
    "BodyMesh", "BodyMeshError", "DrapeOptions", "DrapeResult", "GarmentMesh", "MeshingError", "SimOptions",
    "drape", "measure_body", "mesh_pattern", "read_body_mesh", "write_drape",
]
