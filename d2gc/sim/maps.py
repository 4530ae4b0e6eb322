"""Per-triangle strain and body-pressure maps of a draped garment, aggregated per panel.

Strain: the deformation gradient F (3x2) of each triangle maps its flat pattern shape
(rest) to its draped shape; the stretch along the pattern's two in-plane directions is
``|F e_x| - 1`` (across the panel, weft) and ``|F e_y| - 1`` (along it, warp), and the
largest principal stretch (F's largest singular value) minus 1 is the headline number.
Positive is stretched, negative compressed.

Pressure (tightness): the body's penalty contact pushes a vertex with ``ke * depth``,
depth being how far the vertex lies inside the contact band around the body; divided by
the vertex's share of cloth area this is a pressure in pascals, averaged per triangle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from d2gc.sim.mesh import GarmentMesh

CM = 0.01


@dataclass(frozen=True)
class PanelStats:
    name: str
    strain_max: float
    strain_mean: float  # area-weighted, of the largest principal stretch - 1
    weft_mean: float
    warp_mean: float
    pressure_max: float  # Pa
    pressure_mean: float  # Pa, area-weighted over the panel
    contact_area: float  # fraction of the panel's area touching the body
    # the pressure that 1 % of the panel's area exceeds, and the strain 5 % of it exceeds: at a
    # coarse resolution a few triangles pressed into the body set pressure_max (a loose tee's
    # reaches 160 kPa at 4 cm, its pressure_p99 18 kPa; a pencil skirt as narrow as 0.6 hips at
    # the hem 37 kPa), so these tell a tight panel from a spike (d2gc fit reads them)
    pressure_p99: float = 0.0  # Pa
    strain_p95: float = 0.0

    def to_json(self) -> dict:
        return {k: (round(v, 6) if isinstance(v, float) else v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class Maps:
    strain: np.ndarray  # (m,) largest principal stretch - 1, per triangle
    weft: np.ndarray  # (m,)
    warp: np.ndarray  # (m,)
    pressure: np.ndarray  # (m,) Pa
    rest_area: np.ndarray  # (m,) m^2
    panels: tuple[PanelStats, ...]


def strain_per_triangle(rest_uv_m: np.ndarray, draped: np.ndarray, tris: np.ndarray):
    """(principal, weft, warp, rest area) per triangle."""
    u = rest_uv_m[tris]
    x = draped[tris]
    dm = np.stack([u[:, 1] - u[:, 0], u[:, 2] - u[:, 0]], axis=2)  # (m, 2, 2) columns = edges
    ds = np.stack([x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]], axis=2)  # (m, 3, 2)
    det = dm[:, 0, 0] * dm[:, 1, 1] - dm[:, 0, 1] * dm[:, 1, 0]
    inv = np.stack([np.stack([dm[:, 1, 1], -dm[:, 0, 1]], 1), np.stack([-dm[:, 1, 0], dm[:, 0, 0]], 1)], 1)
    inv = inv / det[:, None, None]
    f = ds @ inv  # (m, 3, 2)
    sing = np.linalg.svd(f, compute_uv=False)
    weft = np.linalg.norm(f[:, :, 0], axis=1) - 1.0
    warp = np.linalg.norm(f[:, :, 1], axis=1) - 1.0
    return sing[:, 0] - 1.0, weft, warp, np.abs(det) / 2


def vertex_area(tris: np.ndarray, tri_area: np.ndarray, n: int) -> np.ndarray:
    out = np.zeros(n)
    for k in range(3):
        np.add.at(out, tris[:, k], tri_area / 3)
    return out


def pressure_per_triangle(signed_dist: np.ndarray, tris: np.ndarray, tri_area: np.ndarray,
                          band: float, ke: float) -> np.ndarray:
    depth = np.clip(band - signed_dist, 0.0, None)
    area = np.maximum(vertex_area(tris, tri_area, len(signed_dist)), 1e-12)
    p_vertex = ke * depth / area
    return p_vertex[tris].mean(axis=1)


def area_quantile(values: np.ndarray, weights: np.ndarray, share: float) -> float:
    """The smallest value that the items holding ``1 - share`` of the weight do not exceed."""
    order = np.argsort(values, kind="stable")
    cumulative = np.cumsum(weights[order])
    k = int(np.searchsorted(cumulative, share * cumulative[-1]))
    return float(values[order][min(k, len(values) - 1)])


def _panel_stats(name, sel, strain, weft, warp, pressure, area, contact_band_hit) -> PanelStats:
    a = area[sel]
    w = a / max(a.sum(), 1e-12)
    return PanelStats(
        name, float(strain[sel].max()), float((strain[sel] * w).sum()), float((weft[sel] * w).sum()),
        float((warp[sel] * w).sum()), float(pressure[sel].max()), float((pressure[sel] * w).sum()),
        float((contact_band_hit[sel] * w).sum()),
        area_quantile(pressure[sel], a, 0.99), area_quantile(strain[sel], a, 0.95),
    )


def compute_maps(garment: GarmentMesh, draped: np.ndarray, signed_dist: np.ndarray,
                 band: float, ke: float) -> Maps:
    tris = garment.triangles()
    strain, weft, warp, area = strain_per_triangle(garment.uvs() * CM, draped, tris)
    pressure = pressure_per_triangle(signed_dist, tris, area, band, ke)
    touching = (signed_dist[tris] < band).any(axis=1).astype(float)
    owner = garment.triangle_panel()
    stats = tuple(
        _panel_stats(p.name, owner == i, strain, weft, warp, pressure, area, touching)
        for i, p in enumerate(garment.panels)
    )
    return Maps(strain, weft, warp, pressure, area, stats)
