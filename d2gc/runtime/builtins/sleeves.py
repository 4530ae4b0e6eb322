"""Built-ins of the sleeve library (d2gc/library/sleeves.d2g): the sleeve cap, the evening of the
front and back openings, and the ruffle stretch of an opening (construction/sleeves.md §4, §5, §7.2).

The sleeve cap (d2gc's rule; GarmentCode runs an early-stopping L-BFGS-B whose result is chaotic in
round-off, sleeves.md §4.6). In the armhole's own frame the torso cut runs from (0, 0) to the
shoulder point T = (incl, depth); the cap is the cubic

    Q0 = T,  Q1 = T + λ0·τ0,  Q2 = Q3 − λ1·τ1,  Q3 = T + D·u,

with u = (−sin a, −cos a) the armhole's vertical turned by the rest angle a, τ0 = (0, −1) and
τ1 = the unit blend of u with straight down (mix > 0) or straight left (mix ≤ 0): GarmentCode's
target tangents, met exactly by construction. D is fixed by the cap's arc length *equalling* the
armhole's (Newton on a 64-node Gauss–Legendre length). (λ0, λ1) minimise

    K(λ0, λ1)² + 0.001·(D − |T|)²,   K = (∫ κ⁸ ds / ℓ)^(1/8),

GarmentCode's objective with its soft length and tangent terms made exact and its (non-smooth,
flat-valleyed) maximum curvature replaced by the L8 mean curvature, which is smooth and has one
minimum. Solved by damped Newton with central-difference derivatives evaluated as one numpy batch
per step: 5–13 steps, 2–10 ms, deterministic, converged to < 1e-6 of the chord.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from d2gc.runtime.builtins.core import flat_edges
from d2gc.runtime.builtins.registry import CAP_STEPS, FIT_STEPS, BuiltinError, builtin
from d2gc.runtime.geometry import GeometryError
from d2gc.runtime.operators import Edge, extend_chain

#: the curvature norm the cap minimises (even, so that κ⁸ is smooth through inflections)
CAP_NORM = 8
#: weight of the squared end extension D − |T| against the squared curvature (GarmentCode's 0.001 /cm²)
END_PENALTY = 0.001
#: Gauss–Legendre nodes for the cap's length and curvature integrals (exact to ~1e-12 here)
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(64)
_T = (_NODES + 1) / 2
_W = _WEIGHTS / 2
#: relative control points of the armhole cut (the torso's projection), sleeves.md §4.1
PROJECTION_CONTROLS = ((0.2, -0.35), (0.5, -0.2))
#: GarmentCode's evening tolerance: 0.2 cm expressed as a parameter fraction (sleeves.md §5 step 4)
EVEN_TOL_CM = 0.2


# --- cubic Bézier batches ------------------------------------------------------------------------

def _derivatives(q: np.ndarray):
    """First and second derivatives at the quadrature nodes; q has shape (batch, 4, 2)."""
    t = _T[None, :, None]
    a, b, c = q[:, 1] - q[:, 0], q[:, 2] - q[:, 1], q[:, 3] - q[:, 2]
    d1 = 3 * ((1 - t) ** 2 * a[:, None] + 2 * (1 - t) * t * b[:, None] + t ** 2 * c[:, None])
    d2 = 6 * ((1 - t) * (b - a)[:, None] + t * (c - b)[:, None])
    return d1, d2


def _lengths(q: np.ndarray) -> np.ndarray:
    d1, _ = _derivatives(q)
    return np.sqrt((d1 ** 2).sum(-1)) @ _W


def cubic_length(points) -> float:
    return float(_lengths(np.asarray(points, float)[None])[0])


def projection_points(incl: float, depth: float) -> np.ndarray:
    """The armhole cut (0, 0) → (incl, depth) as absolute control points."""
    end = np.array([incl, depth])
    perp = np.array([-depth, incl])
    pts = [np.zeros(2)] + [u * end + w * perp for u, w in PROJECTION_CONTROLS] + [end]
    return np.array(pts)


# --- the cap -----------------------------------------------------------------------------------

class _CapFrame:
    """The fixed data of one cap problem. B'(t) and B''(t) of the cap are linear in (λ0, λ1, D),
    so both are precomputed as three node-wise basis vectors each."""

    def __init__(self, incl: float, depth: float, rest: float, mix: float):
        self.top = np.array([incl, depth])
        self.u = np.array([-math.sin(rest), -math.cos(rest)])
        self.tau0 = np.array([0.0, -1.0])
        blend = (1 - mix) * self.u + (np.array([0.0, -mix]) if mix > 0 else np.array([mix, 0.0]))
        self.tau1 = blend / np.linalg.norm(blend)
        self.target = cubic_length(projection_points(incl, depth))
        self.chord = float(np.hypot(incl, depth))
        self.last_d = 1.05 * self.chord
        t = _T[:, None]
        # B' = 3[(1-t)²(Q1-Q0) + 2(1-t)t(Q2-Q1) + t²(Q3-Q2)] with Q1-Q0 = λ0τ0,
        # Q2-Q1 = Du - λ1τ1 - λ0τ0, Q3-Q2 = λ1τ1; B'' = 6[(1-t)(b-a) + t(c-b)] likewise
        self.d1 = (3 * ((1 - t) ** 2 - 2 * (1 - t) * t) * self.tau0,
                   3 * (t ** 2 - 2 * (1 - t) * t) * self.tau1,
                   6 * (1 - t) * t * self.u)
        self.d2 = (6 * (t - 2 * (1 - t)) * self.tau0,
                   6 * (2 * t - (1 - t)) * self.tau1,
                   6 * (1 - 2 * t) * self.u)

    def polygons(self, l0, l1, d) -> np.ndarray:
        l0, l1, d = (np.asarray(x, float)[:, None] for x in (l0, l1, d))
        q0 = np.broadcast_to(self.top, l0.shape[:1] + (2,))
        q3 = self.top + d * self.u
        return np.stack([q0, self.top + l0 * self.tau0, q3 - l1 * self.tau1, q3], axis=1)

    @staticmethod
    def _combine(basis, l0, l1, d) -> np.ndarray:
        return l0[:, None, None] * basis[0] + l1[:, None, None] * basis[1] + d[:, None, None] * basis[2]

    def end_distance(self, l0, l1) -> np.ndarray:
        """D with len = target for each (λ0, λ1): Newton from the last solution, dlen/dD exact."""
        l0, l1 = np.asarray(l0, float), np.asarray(l1, float)
        d = np.full(l0.shape, self.last_d)
        for _ in range(30):
            d1 = self._combine(self.d1, l0, l1, d)
            speed = np.sqrt((d1 ** 2).sum(-1))
            slope = ((d1 * self.d1[2]).sum(-1) / speed) @ _W
            step = (speed @ _W - self.target) / np.maximum(slope, 1e-3)
            d = np.maximum(d - step, 0.05 * self.chord)
            if np.max(np.abs(step)) < 1e-12 * self.chord:
                break
        self.last_d = float(d[0])  # warm start of the next batch (deterministic sequence)
        return d

    def objective(self, l0, l1) -> np.ndarray:
        l0, l1 = np.asarray(l0, float), np.asarray(l1, float)
        d = self.end_distance(l0, l1)
        d1 = self._combine(self.d1, l0, l1, d)
        d2 = self._combine(self.d2, l0, l1, d)
        speed = np.sqrt((d1 ** 2).sum(-1))
        kappa = (d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]) / speed ** 3
        curvature = ((kappa ** CAP_NORM * speed) @ _W / self.target) ** (1 / CAP_NORM)
        return curvature ** 2 + END_PENALTY * (d - self.chord) ** 2


_STENCIL = np.array([(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)], float)


def _newton(frame: _CapFrame) -> tuple[float, float]:
    """Damped Newton on log ∫κ⁸ds over (λ0, λ1); each trial point is evaluated together with its
    derivative stencil (one batch), so an accepted step costs one batch."""
    x = np.array([0.45, 0.35]) * frame.chord
    h = 1e-4 * frame.chord
    f = frame.objective(*(x + h * _STENCIL).T)
    for _ in range(60):
        grad, hess = _stencil_derivatives(f, h)
        step = _descent_step(hess, grad)
        norm = np.max(np.abs(step))
        if norm < 1e-6 * frame.chord:  # converged: the Newton step is below 0.02 µm per cm of chord
            x = x + step
            break
        scale = min(1.0, 0.25 * frame.chord / norm) if norm > 0 else 1.0
        for _ in range(12):  # a step that cannot decrease the objective after 12 halvings is round-off
            trial = x + scale * step
            if np.all(trial > h):
                g = frame.objective(*(trial + h * _STENCIL).T)
                if g[0] <= f[0] + 1e-4 * scale * float(grad @ step) + 1e-15 * abs(f[0]):
                    break
            scale /= 2
        else:
            break
        x, f = trial, g
    if not np.all(np.isfinite(x)) or np.any(x <= 0):
        raise GeometryError("sleeve-cap-unsolvable", lambda0=float(x[0]), lambda1=float(x[1]))
    return float(x[0]), float(x[1])


def _stencil_derivatives(f: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    grad = np.array([f[1] - f[2], f[3] - f[4]]) / (2 * h)
    hxx = (f[1] - 2 * f[0] + f[2]) / h ** 2
    hyy = (f[3] - 2 * f[0] + f[4]) / h ** 2
    hxy = (f[5] - f[6] - f[7] + f[8]) / (4 * h * h)
    return grad, np.array([[hxx, hxy], [hxy, hyy]])


def _descent_step(hess: np.ndarray, grad: np.ndarray) -> np.ndarray:
    """Newton step; Levenberg-shifted when the Hessian is not positive definite."""
    lowest = np.linalg.eigvalsh(hess)[0]
    shift = 0.0 if lowest > 1e-9 else 1e-6 - lowest + 1e-3 * np.abs(hess).max()
    return -np.linalg.solve(hess + shift * np.eye(2), grad)


@lru_cache(maxsize=256)
def solve_cap(incl: float, depth: float, rest: float, mix: float) -> tuple[tuple[float, float], ...]:
    """The cap's control polygon (Q0 = shoulder point T, Q1, Q2, Q3 = bottom), rest in radians."""
    if not (incl > 0 and depth > 0):
        raise GeometryError("sleeve-cap-unsolvable", incl=incl, depth=depth)
    frame = _CapFrame(incl, depth, rest, mix)
    l0, l1 = _newton(frame)
    d = frame.end_distance(np.array([l0]), np.array([l1]))
    q = frame.polygons(np.array([l0]), np.array([l1]), d)[0]
    return tuple((float(p[0]), float(p[1])) for p in q)


# --- evening of the front and back openings (sleeves.md §5) ---------------------------------------

def _line_hits(seg: Edge, a: np.ndarray, b: np.ndarray) -> list[float]:
    """Curve parameters in [0, 1] where the cubic crosses the segment a→b (real cubic roots)."""
    q = np.array(seg.controls())
    direction = b - a
    normal = np.array([-direction[1], direction[0]])
    dist = (q - a) @ normal
    coeffs = [-dist[0] + 3 * dist[1] - 3 * dist[2] + dist[3], 3 * dist[0] - 6 * dist[1] + 3 * dist[2],
              -3 * dist[0] + 3 * dist[1], dist[0]]
    hits = []
    for root in np.roots(coeffs):
        if abs(root.imag) > 1e-8 or not 0 <= root.real <= 1:
            continue
        foot = np.array(seg.point(float(root.real)))
        along = (foot - a) @ direction / (direction @ direction)
        if 0 <= along <= 1:
            hits.append(float(root.real))
    return sorted(hits)


def _rotate_about_first(chain: tuple[Edge, ...], angle: float) -> tuple[Edge, ...]:
    origin = chain[0].start
    return tuple(s.rotated(angle, origin) for s in chain)


def even_openings(front: Edge, back: Edge) -> tuple[tuple[Edge, ...], tuple[Edge, ...]]:
    """Move the top of the front opening to the back so that both get the same chord, then turn
    both so that the line between their bottom points is vertical (sleeves.md §5)."""
    bf, tf = np.array(front.start), np.array(front.end)
    bb, tb = np.array(back.start), np.array(back.end)
    if np.array_equal(tf, tb):  # front_w == back_w: GarmentCode skips the whole step
        return (front,), (back,)
    mirrored = tf + np.array([bb[0] - tb[0], -(bb[1] - tb[1])])
    slope = mirrored - bf
    mid = (bf + mirrored) / 2
    normal = np.array([-slope[1], slope[0]])
    hits = _line_hits(front, mid - 20 * normal, mid + 20 * normal)
    tol = EVEN_TOL_CM / front.length()
    fronts, backs = (front,), (back,)
    if hits and not (abs(hits[0]) < tol or abs(hits[0] - 1) < tol):
        lower, upper = front.split_at(hits[0])
        moved = upper.reflected((0.0, 0.0), (1.0, 0.0)).reversed()
        moved = moved.translated((tb[0] - moved.start[0], tb[1] - moved.start[1]))
        fronts, backs = (lower,), (back, moved)
    # GarmentCode's arctan(−v_x / v_y); a horizontal slope (never seen) turns by a quarter
    phi = math.atan(-slope[0] / slope[1]) if slope[1] != 0 else math.copysign(math.pi / 2, -slope[0])
    return _rotate_about_first(fronts, -phi), _rotate_about_first(backs, phi)


def _geometry(fn, *args):
    try:
        return fn(*args)
    except GeometryError as error:
        raise BuiltinError(f"sleeve geometry failed: {error.reason}") from error


# --- built-ins -----------------------------------------------------------------------------------

@builtin("sleeve_cap", ["incl: length", "depth: length", "rest: angle", "mix: ratio"], "edge",
         doc="the sleeve cap (opening) from its bottom point to the shoulder point (incl, depth): "
             "exact armhole length and end tangents, least curvature (d2gc's rule, sleeves.md §4)",
         cost=CAP_STEPS)
def _sleeve_cap(ctx, incl, depth, rest, mix):
    if not (incl > 0 and depth > 0):
        raise BuiltinError(f"a sleeve cap needs a positive armhole width and depth, got {incl:.6g} cm "
                           f"× {depth:.6g} cm")
    q = _geometry(solve_cap, float(incl), float(depth), math.radians(rest), float(mix))
    cap = Edge.cubic(q[0], q[3], q[1], q[2], relative=False).reversed()
    return cap.made_at(ctx.location)


@builtin("even_openings", ["front: edge", "back: edge"], "[any]",
         doc="[front opening edges, back opening edges] with the same chord (sleeves.md §5)", cost=FIT_STEPS // 2)
def _even_openings(ctx, front, back):
    fronts, backs = _geometry(even_openings, front, back)
    return [[s.made_at(ctx.location) for s in side] for side in (fronts, backs)]


@builtin("stretch_chord", ["edges: edges", "factor: ratio"], "[edge]",
         doc="copies of a chain stretched along its chord by a factor (the cap ruffle, sleeves.md §7.2)")
def _stretch_chord(ctx, edges, factor):
    chain = tuple(flat_edges(edges))
    return [s.made_at(ctx.location) for s in _geometry(extend_chain, chain, float(factor))]


@builtin("chord", ["edges: edges"], "point", doc="end of the chain minus its start")
def _chord(ctx, edges):
    flat = flat_edges(edges)
    return (flat[-1].end[0] - flat[0].start[0], flat[-1].end[1] - flat[0].start[1])
