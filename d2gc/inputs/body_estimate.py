"""Completing a body from a few measurements: height and any of the other 25.

GarmentCode ships three bodies with every measurement: mean_female, mean_all and
mean_male (its assets/bodies, MIT licence; copies in ``d2gc/inputs/bodies/``). Three bodies
are far too few to fit a regression of 25 measurements on a handful of others, so a
measurement that is not given is estimated by proportional scaling of a bundled body:

1. Shape: the bundled bodies span a path mean_female -> mean_all -> mean_male. The point of
   the path whose proportions (the ratios of the given girths to one another, of the given
   lengths to the height) are closest to the given ones is the template. Without such
   evidence (height alone, or one girth) the template is mean_all.
2. Size: the measurements fall into groups that grow together (``ZONES``: the head, the
   torso from nape to waist, the hip depth, the arm, the bust, waist and hip girths, the
   frame of shoulders and neck, the wrist). A group with given members scales the
   template's values by the geometric mean of their ratios to the template (so an
   estimated part of a girth stays smaller than its whole, an estimated front as much
   longer than its back as the template's). A group without is scaled by a rule of
   thumb: lengths follow height; a girth follows the other girths given, or height^0.5
   when none is (weight grows about as height squared, so a cross-section as height, a
   girth as its square root); the shoulders and neck lie between height and bust; the
   wrist follows the shoulders.
3. Angles: the arm pose and the shoulder slope are the template's; the side slope from
   waist to hips (hip_inclination) follows (hips - waist) / hips_line, as the template's
   does.

Given values are kept exactly. Estimates are rounded to 0.1 cm or degree (no more is
known about them) and kept in each measurement's plausible range. Each bundled body is
reproduced from its own height, bust, waist and hips.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Mapping

import yaml

from d2gc.inputs.body import BY_NAME, MEASUREMENTS

BODIES_DIR = Path(__file__).with_name("bodies")
#: the shape path, in order: mean_all (its midpoint) is the template without evidence
SHAPE_PATH = ("mean_female", "mean_all", "mean_male")
#: the points of the path tried, so that the template is one of a few plain blends
SHAPE_STEPS = 20
#: pull towards mean_all, small enough that any shape evidence outweighs it
SHAPE_PRIOR = 1e-4
ROUND_TO = 1  # decimals of an estimate


@lru_cache(maxsize=1)
def bundled_bodies() -> Mapping[str, Mapping[str, float]]:
    """GarmentCode's mean bodies shipped with d2gc, by name."""
    out = {}
    for name in SHAPE_PATH:
        data = yaml.safe_load((BODIES_DIR / f"{name}.yaml").read_text(encoding="utf-8"))
        out[name] = MappingProxyType({k: float(v) for k, v in data["body"].items()})
    return MappingProxyType(out)


# --- the template: a point of the shape path ----------------------------------------------

def shape_weights(t: float) -> dict[str, float]:
    """The bundled bodies' weights at ``t`` in [0, 1] (0 mean_female, 0.5 mean_all, 1 mean_male)."""
    first, middle, last = SHAPE_PATH
    if t <= 0.5:
        w = 2 * t
        return {name: weight for name, weight in ((first, 1 - w), (middle, w)) if weight > 0}
    w = 2 * t - 1
    return {name: weight for name, weight in ((middle, 1 - w), (last, w)) if weight > 0}


def template_at(t: float) -> dict[str, float]:
    bodies = bundled_bodies()
    weights = shape_weights(t)
    return {m.name: sum(w * bodies[b][m.name] for b, w in weights.items()) for m in MEASUREMENTS}


# --- the groups that scale together ---------------------------------------------------------

Factors = Mapping[str, float]


@dataclass(frozen=True, slots=True)
class Zone:
    """Measurements that grow together, and the factor for them when none is given."""

    name: str
    members: tuple[str, ...]
    kind: str  # "length" (one scale with height in the shape fit) or "girth" (a common free scale)
    fallback: Callable[[Factors, Factors], float]  # (factors so far, factors of measured zones)


GIRTH_ZONES = ("bust", "waist", "hips")


def _girth_fallback(_: Factors, measured: Factors) -> float:
    known = [measured[z] for z in GIRTH_ZONES if z in measured]
    if known:
        return math.exp(sum(math.log(f) for f in known) / len(known))
    return math.sqrt(measured["stature"])


ZONES: tuple[Zone, ...] = (
    Zone("stature", ("height",), "length", lambda f, m: 1.0),  # height is always given
    Zone("head", ("head_l",), "length", lambda f, m: f["stature"]),
    # nape to waist at the back and its front counterparts: a long back has a long front
    Zone("torso", ("waist_line", "waist_over_bust_line", "bust_line", "vert_bust_line", "armscye_depth"), "length",
         lambda f, m: f["stature"]),
    Zone("hip_depth", ("hips_line", "crotch_hip_diff"), "length", lambda f, m: f["stature"]),
    Zone("arm", ("arm_length",), "length", lambda f, m: f["stature"]),
    Zone("bust", ("bust", "underbust", "back_width", "bust_points"), "girth", _girth_fallback),
    Zone("waist", ("waist", "waist_back_width"), "girth", _girth_fallback),
    Zone("hips", ("hips", "hip_back_width", "leg_circ", "bum_points"), "girth", _girth_fallback),
    Zone("frame", ("shoulder_w", "neck_w"), "girth", lambda f, m: math.sqrt(f["stature"] * f["bust"])),
    Zone("wrist", ("wrist",), "girth", lambda f, m: f["frame"]),
)
#: measurements kept from the template, not scaled
TEMPLATE_ANGLES = ("arm_pose_angle", "shoulder_incl")


def _log_ratios(given: Mapping[str, float], template: Mapping[str, float], names) -> list[float]:
    return [math.log(given[n] / template[n]) for n in names if n in given]


def zone_factors(given: Mapping[str, float], template: Mapping[str, float]) -> dict[str, float]:
    """Each zone's scale: from its given members, else its fallback (which may use any measured
    zone, and the zones before it in ZONES)."""
    measured: dict[str, float] = {}
    for zone in ZONES:
        logs = _log_ratios(given, template, zone.members)
        if logs:
            measured[zone.name] = math.exp(sum(logs) / len(logs))
    factors = dict(measured)
    for zone in ZONES:
        if zone.name not in factors:
            factors[zone.name] = zone.fallback(factors, measured)
    return factors


# --- the shape fit ---------------------------------------------------------------------------

def shape_misfit(given: Mapping[str, float], t: float) -> float:
    """How far the given proportions are from the template's at ``t`` (squared log ratios)."""
    template = template_at(t)
    stature = math.log(given["height"] / template["height"])
    lengths = [r - stature for z in ZONES if z.kind == "length"
               for r in _log_ratios(given, template, z.members)]
    girths = [r for z in ZONES if z.kind == "girth" for r in _log_ratios(given, template, z.members)]
    scale = sum(girths) / len(girths) if girths else 0.0
    residuals = lengths + [r - scale for r in girths]
    return sum(r * r for r in residuals) + SHAPE_PRIOR * (t - 0.5) ** 2


def fitted_shape(given: Mapping[str, float]) -> float:
    """The point of the shape path (a multiple of 1/SHAPE_STEPS) closest to the given proportions."""
    candidates = [i / SHAPE_STEPS for i in range(SHAPE_STEPS + 1)]
    return min(candidates, key=lambda t: (round(shape_misfit(given, t), 12), abs(t - 0.5)))


# --- completing ------------------------------------------------------------------------------

@dataclass(frozen=True)
class Completion:
    """A full set of measurements, which of them were estimated, and the template used."""

    values: Mapping[str, float]
    estimated: tuple[str, ...]
    template: Mapping[str, float]  # bundled body name -> weight


def _hip_inclination(values: Mapping[str, float], template: Mapping[str, float]) -> float:
    # the side from waist to hips: its run is a share of (hips - waist) over the rise hips_line
    slope = (values["hips"] - values["waist"]) / values["hips_line"]
    template_slope = (template["hips"] - template["waist"]) / template["hips_line"]
    tangent = math.tan(math.radians(template["hip_inclination"])) * slope / template_slope
    return math.degrees(math.atan(tangent))


def _in_range(name: str, value: float) -> float:
    spec = BY_NAME[name]
    return min(max(round(value, ROUND_TO), spec.low), spec.high)


def complete(given: Mapping[str, float]) -> Completion:
    """Every measurement, the given ones kept; ``given`` must contain ``height``."""
    if "height" not in given:
        raise ValueError("a body is completed from its height: `height` must be given")
    t = fitted_shape(given)
    template = template_at(t)
    factors = zone_factors(given, template)
    values = dict(given)
    for zone in ZONES:
        for name in zone.members:
            if name not in values:
                values[name] = _in_range(name, template[name] * factors[zone.name])
    for name in TEMPLATE_ANGLES:
        values.setdefault(name, _in_range(name, template[name]))
    if "hip_inclination" not in values:
        values["hip_inclination"] = _in_range("hip_inclination", _hip_inclination(values, template))
    estimated = tuple(m.name for m in MEASUREMENTS if m.name not in given)
    weights = {name: round(w, 2) for name, w in shape_weights(t).items()}
    return Completion(MappingProxyType(values), estimated, MappingProxyType(weights))
