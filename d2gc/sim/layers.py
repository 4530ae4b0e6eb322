"""Panels that start in one plane, overlapping: moved apart along their normal before the drape.

GarmentCode places panels flat in front of or behind the body, and some designs put two of them
in the same plane where their outlines overlap: the tiers of a levels skirt (a lower tier's top
lies over the upper tier's hem until the seam pulls it down), the left and right cuff skirts of
pants, sleeves over the front of a wide skirt (23 of the corpus' 492 `ok` cases). Cloth that
starts coplanar has no side: the first wrinkle puts one layer through the other, and self-contact
then holds the crossing in place (`random/dev_1108`: 176 crossing edges from the fourth frame on,
none at the start). Here every group of parallel panels whose outlines overlap and whose planes
lie closer than ``gap_cm`` is spread into layers ``gap_cm`` apart, centred on the group's plane, so
that self-contact sees which side each layer is on. The rest of the placement is unchanged.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.sparse as sp
import shapely
from scipy.sparse.csgraph import connected_components

from d2gc.sim.measure_body import plane_frame
from d2gc.sim.mesh import GarmentMesh, PanelMesh

#: Distance between two layers (cm): five times the cloth's 2 mm self-contact distance, so the
#: first frames' wrinkles do not bring the layers into contact, and small beside the 5-20 cm
#: between GarmentCode's panels and the body.
LAYER_GAP_CM = 1.0
#: Panels are parallel when their normals agree this closely (cos of about 2.6 degrees).
PARALLEL_COS = 0.999
#: Outlines that share less than this area (cm^2) are touching, not overlapping.
MIN_OVERLAP_CM2 = 1.0


def _normal(panel: PanelMesh) -> np.ndarray:
    """The panel's unit normal in the world, from its placed triangles (area-weighted)."""
    p = panel.positions[panel.triangles]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]).sum(axis=0)
    return n / np.linalg.norm(n)


def _outline(panel: PanelMesh) -> np.ndarray:
    """The placed boundary loop (cm): each edge's vertices from start to end, the last left out."""
    return np.concatenate([panel.positions[ids[:-1]] for ids in panel.edge_vertices])


def _depth(panel: PanelMesh, axis: np.ndarray) -> float:
    """Where the (flat) panel lies along ``axis`` (cm)."""
    return float(axis @ panel.positions.mean(axis=0))


def overlapping_pairs(garment: GarmentMesh, gap_cm: float = LAYER_GAP_CM,
                      normals: list[np.ndarray] | None = None) -> list[tuple[int, int, float]]:
    """(panel i, panel j, shared area in cm^2) for every two panels that are parallel, whose
    planes are closer than ``gap_cm``, and whose outlines overlap by ``MIN_OVERLAP_CM2`` or more."""
    normals = normals if normals is not None else [_normal(p) for p in garment.panels]
    outlines = [_outline(p) for p in garment.panels]
    out = []
    candidates = _close_boxes(outlines, gap_cm)
    for i, panel in enumerate(garment.panels):
        u, _, w = plane_frame(normals[i])
        basis = np.stack([u, w])
        polygon_i = None
        for j in candidates.get(i, ()):
            if abs(normals[i] @ normals[j]) < PARALLEL_COS:
                continue
            if abs(_depth(garment.panels[j], normals[i]) - _depth(panel, normals[i])) >= gap_cm:
                continue
            if polygon_i is None:
                polygon_i = shapely.Polygon(outlines[i] @ basis.T).buffer(0)
            area = polygon_i.intersection(shapely.Polygon(outlines[j] @ basis.T).buffer(0)).area
            if area >= MIN_OVERLAP_CM2:
                out.append((i, j, float(area)))
    return out


def _close_boxes(outlines: list[np.ndarray], gap_cm: float) -> dict[int, list[int]]:
    """Panel i -> the panels j > i whose bounding boxes, grown by ``gap_cm``, meet i's: the only
    ones whose outlines can overlap within the gap. A spatial index (shapely's STRtree on the
    boxes' x-y extents, then the z extents compared) finds them in about n log n, where
    comparing every pair made 2,000 panels take minutes."""
    if len(outlines) < 2:
        return {}
    low = np.array([o.min(axis=0) for o in outlines]) - gap_cm
    high = np.array([o.max(axis=0) for o in outlines]) + gap_cm
    boxes = shapely.box(low[:, 0], low[:, 1], high[:, 0], high[:, 1])
    left, right = shapely.STRtree(boxes).query(boxes, predicate="intersects")
    keep = (left < right) & (low[left, 2] <= high[right, 2]) & (low[right, 2] <= high[left, 2])
    found: dict[int, list[int]] = {}
    for i, j in sorted(zip(left[keep].tolist(), right[keep].tolist())):
        found.setdefault(i, []).append(j)
    return found


def layer_shifts(garment: GarmentMesh, gap_cm: float = LAYER_GAP_CM) -> dict[int, float]:
    """Panel index -> distance (cm) to move it along its own normal.

    The panels of each connected group of overlaps are coloured greedily, highest first (a tier
    over the one below it, like shingles; then by name), so that no two overlapping panels share
    a layer; along the group's first panel's normal (which GarmentCode's winding makes point away
    from the body) layer k of L lies at (L - 1) / 2 - k gaps from the group's mean depth, the
    highest outermost."""
    panels = garment.panels
    normals = [_normal(p) for p in panels]
    pairs = overlapping_pairs(garment, gap_cm, normals)
    if not pairs:
        return {}
    i, j = np.array([a for a, _, _ in pairs]), np.array([b for _, b, _ in pairs])
    graph = sp.coo_matrix((np.ones(len(i)), (i, j)), shape=(len(panels), len(panels))).tocsr()
    touching = graph + graph.T
    _, labels = connected_components(touching, directed=False)
    shifts: dict[int, float] = {}
    for label in np.unique(labels[i]):
        group = np.flatnonzero(labels == label).tolist()
        axis = normals[group[0]]
        layer: dict[int, int] = {}
        for k in sorted(group, key=lambda k: (-panels[k].positions[:, 1].mean(), panels[k].name)):
            taken = {layer[m] for m in touching[k].indices if m in layer}
            layer[k] = next(c for c in range(len(group)) if c not in taken)
        centre = np.mean([_depth(panels[k], axis) for k in group])
        top = max(layer.values()) / 2
        for k in group:
            along_axis = centre + (top - layer[k]) * gap_cm - _depth(panels[k], axis)
            shifts[k] = along_axis * float(np.sign(axis @ normals[k]))  # the panel faces +-axis
    return {k: s for k, s in shifts.items() if abs(s) > 1e-9}


def separate_layers(garment: GarmentMesh, gap_cm: float = LAYER_GAP_CM) -> GarmentMesh:
    """The garment with each overlapping coplanar panel moved to its layer (:func:`layer_shifts`);
    the same garment when there are none. The shifts are kept in ``garment.layer_shifts_cm``."""
    shifts = layer_shifts(garment, gap_cm)
    if not shifts:
        return garment
    panels = list(garment.panels)
    for k, s in shifts.items():
        panels[k] = replace(panels[k], positions=panels[k].positions + s * _normal(panels[k]))
    moved = tuple((garment.panels[k].name, round(s, 4)) for k, s in sorted(shifts.items()))
    return replace(garment, panels=tuple(panels), layer_shifts_cm=moved)
