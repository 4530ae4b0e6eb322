"""The 122 GarmentCode design parameters: the one source of truth.

Each row gives the dotted path, the type, the range (or the options), the default, the
unit and what the value is measured against, a one-line description written for both a
pattern maker and an LLM, and GarmentCode's sampler probability of keeping the default.
The typed models, both JSON Schemas, the loaders, the validators, the GarmentCode writer
and the Hypothesis strategies are all derived from this table.

The `left.*` block holds the overrides for the left half of an asymmetric top; its rows
are derived from the right-half rows with their own ranges and defaults (GarmentCode's
default.yaml gives some of them different values).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Any, Mapping


class Kind(enum.Enum):
    BOOL = "bool"
    INT = "int"
    FLOAT = "float"
    SELECT = "select"
    SELECT_NULL = "select_null"


Value = bool | int | float | str | None


@dataclass(frozen=True, slots=True)
class Param:
    """One design parameter."""

    path: str
    kind: Kind
    default: Value
    unit: str
    description: str
    low: float | None = None
    high: float | None = None
    options: tuple[Value, ...] = ()
    default_prob: float | None = None
    # GarmentCode's own `range` list as default.yaml writes it (kept for writing files back).
    gc_range: tuple[Value, ...] = ()

    @property
    def group(self) -> str:
        return self.path.split(".", 1)[0]

    @property
    def is_select(self) -> bool:
        return self.kind in (Kind.SELECT, Kind.SELECT_NULL)

    @property
    def allowed(self) -> tuple[Value, ...]:
        """The options a select accepts (null included for select_null)."""
        if self.kind is Kind.SELECT_NULL and None not in self.options:
            return self.options + (None,)
        return self.options


def _num(path, kind, low, high, default, unit, description, prob=None) -> Param:
    return Param(path, kind, default, unit, description, low=low, high=high,
                 default_prob=prob, gc_range=(low, high))


def f(path, low, high, default, unit, description, prob=None) -> Param:
    return _num(path, Kind.FLOAT, low, high, default, unit, description, prob)


def i(path, low, high, default, unit, description, prob=None) -> Param:
    return _num(path, Kind.INT, low, high, default, unit, description, prob)


def b(path, default, description, prob=None) -> Param:
    return Param(path, Kind.BOOL, default, "bool", description, options=(True, False),
                 default_prob=prob, gc_range=(True, False))


def s(path, options, default, description, prob=None, *, nullable=False, gc_range=None) -> Param:
    kind = Kind.SELECT_NULL if nullable else Kind.SELECT
    opts = tuple(o for o in options if o is not None)
    return Param(path, kind, default, "option", description, options=opts,
                 default_prob=prob, gc_range=tuple(gc_range if gc_range is not None else options))


NECKLINES = ("CircleNeckHalf", "CurvyNeckHalf", "VNeckHalf", "SquareNeckHalf",
             "TrapezoidNeckHalf", "CircleArcNeckHalf", "Bezier2NeckHalf")
CUFFS = ("CuffBand", "CuffSkirt", "CuffBandSkirt", None)
ARMHOLES = ("ArmholeSquare", "ArmholeAngle", "ArmholeCurve")

_RIGHT_HALF: tuple[Param, ...] = (
    b("shirt.strapless", False,
      "Strapless top: no shoulders, sleeves or collar; the top edge is held by the bust. Only a FittedShirt can be strapless.", 0.8),
    f("shirt.length", 0.5, 3.5, 1.2, "fraction of body.waist_line",
      "Length of a loose Shirt from the nape, as a multiple of the nape-to-waist length (1 = ends at the waist, 2 = about mid-thigh). A FittedShirt always ends at the waist.", 0.7),
    f("shirt.width", 1.0, 1.3, 1.05, "factor of body.bust",
      "Chest width of a loose Shirt as a multiple of the bust (1 = no ease, 1.3 = very roomy).", 0.4),
    f("shirt.flare", 0.7, 1.6, 1.0, "factor of the chest width",
      "Hem width of a loose Shirt relative to its chest width (<1 tapers in, >1 flares out).", 0.4),
    s("collar.f_collar", NECKLINES, "CircleNeckHalf",
      "Shape of the front neckline cut: round (Circle), curvy, V, square, trapezoid, circle arc, or a free Bezier curve.", 0.4),
    s("collar.b_collar", NECKLINES, "CircleNeckHalf",
      "Shape of the back neckline cut (same options as the front).", 0.8),
    f("collar.width", -0.5, 1, 0.2, "blend of body.neck_w",
      "Neck opening width: 0 = the neck width, 1 = almost to the shoulder points, negative values narrow it towards 0.", 0.4),
    f("collar.fc_depth", 0.3, 2, 0.4, "fraction of body._bust_line",
      "Front neckline depth as a multiple of the shoulder-to-bust depth (1 = down to the bust line); kept at least 1 cm above the hem.", 0.3),
    f("collar.bc_depth", 0, 2, 0, "fraction of body._bust_line",
      "Back neckline depth as a multiple of the shoulder-to-bust depth (0 = a high back neck).", 0.4),
    i("collar.fc_angle", 70, 110, 95, "deg",
      "Angle of the front neckline's sides (only Trapezoid and CircleArc necklines use it)."),
    i("collar.bc_angle", 70, 110, 95, "deg",
      "Angle of the back neckline's sides (only Trapezoid and CircleArc necklines use it)."),
    f("collar.f_bezier_x", 0.05, 0.95, 0.3, "fraction of the neckline box",
      "Horizontal position of the front Bezier2 neckline's control point.", 0.4),
    f("collar.f_bezier_y", 0.05, 0.95, 0.55, "fraction of the neckline box",
      "Vertical position of the front Bezier2 neckline's control point.", 0.4),
    f("collar.b_bezier_x", 0.05, 0.95, 0.15, "fraction of the neckline box",
      "Horizontal position of the back Bezier2 neckline's control point.", 0.4),
    f("collar.b_bezier_y", 0.05, 0.95, 0.1, "fraction of the neckline box",
      "Vertical position of the back Bezier2 neckline's control point.", 0.4),
    b("collar.f_flip_curve", False,
      "Bend the front neckline the other way (Curvy, CircleArc and Bezier2 necklines).", 0.8),
    b("collar.b_flip_curve", False,
      "Bend the back neckline the other way (Curvy, CircleArc and Bezier2 necklines).", 0.8),
    s("collar.component.style", ("Turtle", "SimpleLapel", "Hood2Panels", None), None,
      "Collar pieces sewn to the neckline: a Turtle band, a SimpleLapel, a two-panel hood, or none (just the cut).", 0.6,
      nullable=True),
    i("collar.component.depth", 2, 8, 7, "cm",
      "Height of the Turtle band or width of the lapel, in cm."),
    b("collar.component.lapel_standing", False,
      "SimpleLapel back piece: a straight standing band (true) or a curved fold-over piece (false)."),
    f("collar.component.hood_depth", 1, 2, 1, "factor of half the neck opening",
      "Hood depth front to back, as a multiple of half the neck opening.", 0.6),
    f("collar.component.hood_length", 1, 1.5, 1, "factor of body.head_l",
      "Hood height, as a multiple of the nape-to-crown length.", 0.6),
    b("sleeve.sleeveless", True,
      "No sleeves: only the armhole is cut (in the armhole_shape chosen).", 0.7),
    s("sleeve.armhole_shape", ARMHOLES, "ArmholeCurve",
      "Armhole cut of a sleeveless top: square, angled, or curved. With sleeves the armhole is always curved.", 0.7),
    f("sleeve.length", 0.1, 1.15, 0.3, "fraction of the arm below the armhole",
      "Sleeve length as a fraction of the arm length left below the armhole (1 = to the wrist); never shorter than 5 cm."),
    f("sleeve.connecting_width", 0, 2, 0.2, "fraction of body._armscye_depth",
      "Armhole depth: the body's armhole depth times (1 + value); at most 1 cm short of the side seam.", 0.6),
    f("sleeve.end_width", 0.2, 2, 1.0, "factor of the armhole width",
      "Width of the sleeve opening as a multiple of the armhole width (never narrower than half the wrist).", 0.4),
    i("sleeve.sleeve_angle", 10, 50, 10, "deg",
      "Angle at which the sleeve leaves the shoulder; angles below the shoulder slope have no effect."),
    f("sleeve.opening_dir_mix", -0.9, 0.8, 0.1, "blend",
      "Tilt of the sleeve cap curve where it meets the armhole (negative = more downward, positive = more sideways).", 1.0),
    b("sleeve.standing_shoulder", False,
      "Square, standing shoulder with a short flat shelf at the top of the sleeve; needs a sleeve angle at least 5 deg above the shoulder slope.", 0.8),
    f("sleeve.standing_shoulder_len", 4, 10, 5.0, "cm",
      "Length of the standing shoulder shelf, in cm."),
    f("sleeve.connect_ruffle", 1, 2, 1, "gathering factor",
      "Gathering of the sleeve cap into the armhole: 1 = flat, 2 = a puff sleeve with twice the cap length.", 0.4),
    f("sleeve.smoothing_coeff", 0.1, 0.4, 0.25, "fraction of the armhole",
      "Where the angled armhole (ArmholeAngle) turns: a fraction of its width and depth.", 0.8),
    s("sleeve.cuff.type", CUFFS, None,
      "Cuff at the end of the sleeve: a straight band, a flared skirt, a band with a flared skirt, or none.", nullable=True),
    f("sleeve.cuff.top_ruffle", 1, 3, 1, "gathering factor",
      "Gathering of the sleeve end into the cuff (the cuff is the sleeve end divided by this, at least the wrist)."),
    f("sleeve.cuff.cuff_len", 0.05, 0.9, 0.1, "fraction of body.arm_length",
      "Cuff length as a fraction of the arm length, taken off the sleeve; at most 70% of the sleeve.", 0.7),
    f("sleeve.cuff.skirt_fraction", 0.1, 0.9, 0.5, "fraction of the cuff length",
      "CuffBandSkirt: the part of the cuff length that is the flared skirt.", 0.5),
    f("sleeve.cuff.skirt_flare", 1, 2, 1.2, "factor of the cuff width",
      "Hem width of a flared cuff relative to its top."),
    f("sleeve.cuff.skirt_ruffle", 1, 1.5, 1.0, "gathering factor",
      "Gathering at the top of a flared cuff.", 0.3),
)

# The left-half block: (right-half path, overrides) for every row GarmentCode repeats under `left.`.
_LEFT_OVERRIDES: tuple[tuple[str, dict[str, Any]], ...] = (
    ("shirt.strapless", {}),
    ("shirt.width", {"default": 1.0}),
    ("shirt.flare", {}),
    ("collar.f_collar", {}),
    ("collar.b_collar", {}),
    ("collar.width", {"low": 0, "default": 0.5}),
    ("collar.fc_angle", {}),
    ("collar.bc_angle", {}),
    ("collar.f_bezier_x", {"default": 0.5}),
    ("collar.f_bezier_y", {"default": 0.3, "default_prob": None}),
    ("collar.b_bezier_x", {"default": 0.5}),
    ("collar.b_bezier_y", {"default": 0.3, "default_prob": None}),
    ("collar.f_flip_curve", {}),
    ("collar.b_flip_curve", {}),
    ("sleeve.sleeveless", {}),
    ("sleeve.armhole_shape", {}),
    ("sleeve.length", {}),
    ("sleeve.connecting_width", {}),
    ("sleeve.end_width", {}),
    ("sleeve.sleeve_angle", {}),
    ("sleeve.opening_dir_mix", {"default": 0.2}),
    ("sleeve.standing_shoulder", {}),
    ("sleeve.standing_shoulder_len", {}),
    ("sleeve.connect_ruffle", {}),
    ("sleeve.smoothing_coeff", {}),
    ("sleeve.cuff.type", {}),
    ("sleeve.cuff.top_ruffle", {"high": 2}),
    ("sleeve.cuff.cuff_len", {}),
    ("sleeve.cuff.skirt_fraction", {}),
    ("sleeve.cuff.skirt_flare", {}),
    ("sleeve.cuff.skirt_ruffle", {}),
)


def _left(base: Param, overrides: dict[str, Any]) -> Param:
    left = replace(base, path="left." + base.path,
                   description="Left half of an asymmetric top (left.enable_asym): " + base.description,
                   **overrides)
    if left.kind in (Kind.INT, Kind.FLOAT):
        left = replace(left, gc_range=(left.low, left.high))
    return left


def _left_block() -> tuple[Param, ...]:
    by_path = {p.path: p for p in _RIGHT_HALF}
    return tuple(_left(by_path[path], overrides) for path, overrides in _LEFT_OVERRIDES)


_BOTTOMS = ("SkirtCircle", "AsymmSkirtCircle", "GodetSkirt", "Pants", "Skirt2",
            "SkirtManyPanels", "PencilSkirt", "SkirtLevels", None)

_META = (
    s("meta.upper", ("FittedShirt", "Shirt", None), None,
      "Upper garment: Shirt (a loose tee-like torso), FittedShirt (a darted bodice that ends at the waist), or none.",
      0.3, nullable=True),
    s("meta.wb", ("StraightWB", "FittedWB", None), None,
      "Waistband: StraightWB (two straight strips), FittedWB (two curved strips shaped to the hips), or none.",
      0.5, nullable=True),
    s("meta.bottom", _BOTTOMS, None,
      "Lower garment: a circle skirt, an asymmetric circle skirt, a godet skirt, pants, a gathered two-panel skirt (Skirt2), a gored skirt, a pencil skirt, a tiered skirt, or none.",
      0.3, nullable=True),
    f("waistband.waist", 1.0, 2, 1.0, "factor of body.waist",
      "Waistband circumference as a multiple of the body at its level (1 = snug, 2 = very loose).", 0.7),
    f("waistband.width", 0.1, 1.0, 0.2, "fraction of body.hips_line",
      "Waistband height as a fraction of the waist-to-hip distance; the band never rises above the waist.", 0.5),
)

_ASYM = (
    b("left.enable_asym", False,
      "Make the top asymmetric: the left half takes its own values from the left.* block instead of mirroring the right. Turns collar pieces off.",
      0.8),
)

_BOTTOM_ROWS = (
    f("skirt.length", -0.2, 0.95, 0.2, "fraction of body._leg_length",
      "Skirt2 length below the hip line, as a fraction of the leg (0 = ends at the hips, 0.95 = near the floor); at least 5 cm in all."),
    f("skirt.rise", 0.5, 1, 1, "fraction of body.hips_line",
      "Where Skirt2's top sits: 1 = the natural waist, 0.5 = halfway down to the hip line.", 0.3),
    f("skirt.ruffle", 1, 2, 1.3, "gathering factor",
      "Gathering of Skirt2 at the waist: the top edge is this many times the waist.", 0.3),
    f("skirt.bottom_cut", 0, 0.9, 0, "fraction of skirt.length",
      "Side slit at Skirt2's hem, as a fraction of the skirt length (GarmentCode reads the product as cm; see docs/deviations.md).",
      0.3),
    i("skirt.flare", 0, 20, 0, "cm",
      "Extra width added at Skirt2's hem on each side, in cm.", 0.5),
    f("flare-skirt.length", -0.2, 0.95, 0.2, "fraction of body._leg_length",
      "Circle, asymmetric and gored skirt length below the hip line, as a fraction of the leg."),
    f("flare-skirt.rise", 0.5, 1, 1, "fraction of body.hips_line",
      "Where a circle or gored skirt's top sits: 1 = the natural waist, 0.5 = halfway to the hips.", 0.3),
    f("flare-skirt.suns", 0.1, 1.95, 0.75, "fraction of a full circle",
      "Fullness of a circle skirt (1 = a full circle, 0.5 = a half circle); also the flare of each gore of SkirtManyPanels."),
    i("flare-skirt.skirt-many-panels.n_panels", 4, 15, 4, "count",
      "Number of gores of SkirtManyPanels."),
    s("flare-skirt.skirt-many-panels.panel_curve", (-0.35, -0.25, -0.15, 0, 0.15, 0.25, 0.35, 0.45), 0,
      "Curvature of each gore's hem, relative to its width (0 = straight)."),
    f("flare-skirt.asymm.front_length", 0.1, 0.9, 0.5, "fraction of the back length",
      "AsymmSkirtCircle: front length as a fraction of the back length (a high-low hem).", 0.5),
    b("flare-skirt.cut.add", False,
      "Cut a V-shaped opening into the circle skirt's hem.", 0.6),
    f("flare-skirt.cut.depth", 0.05, 0.95, 0.5, "fraction of the skirt length",
      "Depth of the hem cut, as a fraction of the skirt length.", 0.6),
    f("flare-skirt.cut.width", 0.05, 0.4, 0.1, "fraction of the skirt length",
      "Width of the hem cut, as a fraction of the skirt length."),
    f("flare-skirt.cut.place", -1, 1, -0.5, "position along the hem",
      "Where the hem cut sits along the hem: positive on the front panel, negative on the back, magnitude along the hem."),
    s("godet-skirt.base", ("Skirt2", "PencilSkirt"), "PencilSkirt",
      "Skirt the godets are inserted into.", 0.7),
    i("godet-skirt.insert_w", 10, 50, 15, "cm",
      "Width of each triangular godet insert at the hem, in cm."),
    i("godet-skirt.insert_depth", 10, 50, 20, "cm",
      "Height of each godet insert, in cm."),
    s("godet-skirt.num_inserts", (4, 6, 8, 10, 12), 4,
      "Total number of godet inserts, shared between front and back."),
    i("godet-skirt.cuts_distance", 0, 10, 5, "cm",
      "Distance between neighbouring godet cuts along the hem, in cm."),
    f("pencil-skirt.length", 0.2, 0.95, 0.4, "fraction of body._leg_length",
      "Pencil skirt length below the hip line, as a fraction of the leg."),
    f("pencil-skirt.rise", 0.5, 1, 1, "fraction of body.hips_line",
      "Where the pencil skirt's top sits: 1 = the natural waist, 0.5 = halfway to the hips.", 0.3),
    f("pencil-skirt.flare", 0.6, 1.5, 1.0, "factor of body.hips",
      "Hem width relative to the hips: <1 tapers (hobble), >1 an A-line; sides curve when not 1.", 0.3),
    i("pencil-skirt.low_angle", -30, 30, 0, "deg",
      "Slope of the hem: 0 = level, otherwise higher on one side.", 0.7),
    f("pencil-skirt.front_slit", 0, 0.9, 0, "fraction of the skirt length",
      "Depth of a slit at the centre front, as a fraction of the length (0 = none).", 0.4),
    f("pencil-skirt.back_slit", 0, 0.9, 0, "fraction of the skirt length",
      "Depth of a slit at the centre back, as a fraction of the length (0 = none).", 0.4),
    f("pencil-skirt.left_slit", 0, 0.9, 0, "fraction of the side length",
      "Depth of a slit in the left side seam, as a fraction of the side (0 = none).", 0.6),
    f("pencil-skirt.right_slit", 0, 0.9, 0, "fraction of the side length",
      "Depth of a slit in the right side seam, as a fraction of the side (0 = none).", 0.6),
    s("pencil-skirt.style_side_cut", ("Sun", "SIGGRAPH_logo", None), None,
      "Decorative cut-out in the side of the pencil skirt: a sun, the SIGGRAPH logo, or none.", 1.0,
      nullable=True, gc_range=("Sun", "SIGGRAPH_logo")),
    s("levels-skirt.base", ("Skirt2", "PencilSkirt", "SkirtCircle", "AsymmSkirtCircle"), "PencilSkirt",
      "Skirt used for the top tier of a tiered skirt."),
    s("levels-skirt.level", ("Skirt2", "SkirtCircle", "AsymmSkirtCircle"), "Skirt2",
      "Skirt used for each added tier."),
    i("levels-skirt.num_levels", 1, 5, 1, "count",
      "Number of tiers added below the top tier."),
    f("levels-skirt.level_ruffle", 1, 1.7, 1.0, "gathering factor",
      "Gathering of each tier into the one above (its top is the previous hem times this)."),
    f("levels-skirt.length", 0.2, 0.95, 0.5, "fraction of body._leg_length",
      "Total length of the tiered skirt below the hip line, as a fraction of the leg."),
    f("levels-skirt.rise", 0.5, 1, 1, "fraction of body.hips_line",
      "Where the tiered skirt's top sits: 1 = the natural waist, 0.5 = halfway to the hips.", 0.3),
    f("levels-skirt.base_length_frac", 0.2, 0.8, 0.5, "fraction of levels-skirt.length",
      "Share of the total length taken by the top tier."),
    f("pants.length", 0.2, 0.9, 0.3, "fraction of body._leg_length",
      "Leg length of the pants as a fraction of the leg, cuff included (0.2 = shorts, 0.9 = full length)."),
    f("pants.width", 1.0, 1.5, 1.0, "factor of the crotch extension",
      "Fullness of the legs: a multiple of the crotch extension (1 = fitted, 1.5 = wide).", 0.5),
    f("pants.flare", 0.5, 1.2, 1.0, "factor of body.leg_circ",
      "Hem width of the legs relative to the thigh: <1 tapered, >1 flared.", 0.3),
    f("pants.rise", 0.5, 1, 1.0, "fraction of body.hips_line",
      "Where the pants' top sits: 1 = the natural waist, 0.5 = halfway to the hips (low rise).", 0.3),
    s("pants.cuff.type", CUFFS, None,
      "Cuff at the end of each leg: a straight band, a flared skirt, a band with a flared skirt, or none.", 0.5,
      nullable=True),
    f("pants.cuff.top_ruffle", 1, 2, 1.0, "gathering factor",
      "Gathering of the leg end into the cuff."),
    f("pants.cuff.cuff_len", 0.05, 0.9, 0.1, "fraction of body._leg_length",
      "Cuff length as a fraction of the leg, taken off the pants leg.", 0.3),
    f("pants.cuff.skirt_fraction", 0.1, 0.9, 0.5, "fraction of the cuff length",
      "CuffBandSkirt on pants: the part of the cuff that is the flared skirt."),
    f("pants.cuff.skirt_flare", 1, 2, 1.2, "factor of the cuff width",
      "Hem width of a flared pants cuff relative to its top."),
    f("pants.cuff.skirt_ruffle", 1, 1.5, 1.0, "gathering factor",
      "Gathering at the top of a flared pants cuff."),
)


def _in_gc_order() -> tuple[Param, ...]:
    right = {p.path: p for p in _RIGHT_HALF}
    order = ("shirt.strapless", "shirt.length", "shirt.width", "shirt.flare")
    head = _META + tuple(right[p] for p in order)
    rest = tuple(p for p in _RIGHT_HALF if p.path not in order)
    return head + rest + _ASYM + _left_block() + _BOTTOM_ROWS


PARAMS: tuple[Param, ...] = _in_gc_order()
"""All parameters, in GarmentCode's default.yaml order."""

BY_PATH: Mapping[str, Param] = MappingProxyType({p.path: p for p in PARAMS})

GROUP_PATHS: frozenset[str] = frozenset(
    ".".join(p.path.split(".")[:k]) for p in PARAMS for k in range(1, p.path.count(".") + 1)
)
"""Every dotted prefix that is a group (``sleeve``, ``sleeve.cuff``, ``left.sleeve.cuff``...)."""


def program_spelling(path: str) -> str:
    """How a garment program writes a parameter or group path: GarmentCode's hyphenated group
    names (``flare-skirt``) are not identifiers, so programs write them with ``_``."""
    return path.replace("-", "_")


#: every parameter and group path as a program may write it -> the table's path
PROGRAM_SPELLINGS: Mapping[str, str] = MappingProxyType(
    {program_spelling(path): path for path in [*BY_PATH, *sorted(GROUP_PATHS)]})


def defaults() -> dict[str, Value]:
    return {p.path: p.default for p in PARAMS}
