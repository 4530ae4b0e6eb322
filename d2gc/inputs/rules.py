"""The cross-parameter rules GarmentCode applies silently, reported as diagnostics.

GarmentCode quietly overrides some values (strapless on a loose shirt, a collar on an
asymmetric top, a waistband above the waist, an over-long cuff) and ignores others that
the selected garment does not read. Each rule here says which parameters are involved and
what value takes effect, so that whoever wrote the design (often an LLM agent) learns why
its value did not hold. The rules never change the design: the compiler applies
GarmentCode's semantics; these only explain them.
"""

from __future__ import annotations

from typing import Callable, Iterable, Iterator

from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.inputs.body import Body
from d2gc.inputs.design import Design
from d2gc.inputs.source import Document

Rule = Callable[[Design, "Body | None", "Document | None"], Iterable[Diagnostic]]

CIRCLE_SKIRTS = ("SkirtCircle", "AsymmSkirtCircle", "SkirtManyPanels")


def _loc(design: Design, doc: Document | None, path: str):
    pointer = design.pointer(path)
    if doc is None:
        return Location(pointer=pointer)
    return doc.location(pointer)


#: meta.bottom -> the rise parameter it reads (a GodetSkirt's is its base's)
_RISE_PATHS = {
    "Skirt2": "skirt.rise", "SkirtCircle": "flare-skirt.rise", "AsymmSkirtCircle": "flare-skirt.rise",
    "SkirtManyPanels": "flare-skirt.rise", "PencilSkirt": "pencil-skirt.rise", "Pants": "pants.rise",
    "SkirtLevels": "levels-skirt.rise",
}


def bottom_rise_path(design: Design) -> str | None:
    """The rise parameter the selected bottom reads."""
    bottom = design.values["meta.bottom"]
    if bottom == "GodetSkirt":
        return "skirt.rise" if design.values["godet-skirt.base"] == "Skirt2" else "pencil-skirt.rise"
    return _RISE_PATHS.get(bottom)


def effective_bottom_rise(design: Design) -> float:
    values = design.values
    path = bottom_rise_path(design)
    if path is None:
        return 1.0
    if values["meta.upper"] == "FittedShirt":
        return 1.0
    return float(values[path])


def _strapless(design: Design, body: Body | None, doc: Document | None) -> Iterator[Diagnostic]:
    values = design.values
    for prefix in ("", "left."):
        if prefix and not values["left.enable_asym"]:
            continue
        path = prefix + "shirt.strapless"
        # without an upper garment the flag is simply unused (param-inactive says so)
        if values[path] and values["meta.upper"] not in (None, "FittedShirt"):
            yield make("rule-strapless-needs-fitted-shirt",
                       f"{path} is true but meta.upper is {values['meta.upper']}; it takes effect as false",
                       _loc(design, doc, path), params=[path, "meta.upper"], value=True, effective=False)


def _asymmetry(design: Design, body: Body | None, doc: Document | None) -> Iterator[Diagnostic]:
    values = design.values
    style = values["collar.component.style"]
    if values["left.enable_asym"] and style is not None and values["meta.upper"] is not None:
        yield make("rule-asymmetry-drops-collar",
                   f"left.enable_asym is on, so collar.component.style = {style} takes effect as null",
                   _loc(design, doc, "collar.component.style"),
                   params=["left.enable_asym", "collar.component.style"], value=style, effective=None)


def _waistband_rise(design: Design, body: Body | None, doc: Document | None) -> Iterator[Diagnostic]:
    values = design.values
    if values["meta.wb"] is None:
        return
    rise = effective_bottom_rise(design) if values["meta.bottom"] else 1.0
    width = float(values["waistband.width"])
    # At rise 1 the band simply sits from the waist down (its rise is 1 - width): that is how a
    # band is worn and nothing the designer asked for is overridden, so nothing is reported.
    if rise < 1 and rise + width > 1 + 1e-12:
        yield make("rule-waistband-lowers-rise",
                   f"rise {rise:g} + waistband.width {width:g} = {rise + width:g} > 1: the band's rise "
                   f"takes effect as {1 - width:g} so it ends at the waist",
                   _loc(design, doc, "waistband.width"), params=["waistband.width", bottom_rise_path(design)],
                   value=rise, effective=1 - width)


def _cuff_length(design: Design, body: Body | None, doc: Document | None) -> Iterator[Diagnostic]:
    values = design.values
    if values["meta.upper"] is None:
        return
    for prefix in ("", "left."):
        if prefix and not values["left.enable_asym"]:
            continue
        if values[prefix + "sleeve.sleeveless"] or values[prefix + "sleeve.cuff.type"] is None:
            continue
        cuff, sleeve = float(values[prefix + "sleeve.cuff.cuff_len"]), float(values[prefix + "sleeve.length"])
        if cuff > 0.7 * sleeve:
            path = prefix + "sleeve.cuff.cuff_len"
            yield make("rule-cuff-length-capped",
                       f"{path} = {cuff:g} is more than 0.7 x {prefix}sleeve.length ({0.7 * sleeve:g}); "
                       f"it takes effect as {0.7 * sleeve:g}",
                       _loc(design, doc, path), params=[path, prefix + "sleeve.length"],
                       value=cuff, effective=0.7 * sleeve)


def _armhole_shape(design: Design, body: Body | None, doc: Document | None) -> Iterator[Diagnostic]:
    values = design.values
    if values["meta.upper"] is None:
        return
    for prefix in ("", "left."):
        if prefix and not values["left.enable_asym"]:
            continue
        path = prefix + "sleeve.armhole_shape"
        if not values[prefix + "sleeve.sleeveless"] and values[path] != "ArmholeCurve":
            yield make("rule-armhole-shape-unused",
                       f"{path} = {values[path]} only applies to sleeveless tops; with sleeves the armhole "
                       "takes effect as ArmholeCurve",
                       _loc(design, doc, path), params=[path, prefix + "sleeve.sleeveless"],
                       value=values[path], effective="ArmholeCurve")


def _fitted_rise(design: Design, body: Body | None, doc: Document | None) -> Iterator[Diagnostic]:
    values = design.values
    path = bottom_rise_path(design)
    if values["meta.upper"] == "FittedShirt" and path and float(values[path]) != 1:
        yield make("rule-fitted-shirt-forces-rise",
                   f"meta.upper is FittedShirt, so {path} = {values[path]:g} takes effect as 1",
                   _loc(design, doc, path), params=["meta.upper", path], value=values[path], effective=1.0)


def _lone_waistband(design: Design, body: Body | None, doc: Document | None) -> Iterator[Diagnostic]:
    values = design.values
    if values["meta.wb"] and not values["meta.bottom"] and not values["meta.upper"]:
        yield make("rule-lone-waistband", "the design is a waistband alone",
                   _loc(design, doc, "meta.wb"), params=["meta.wb", "meta.bottom", "meta.upper"])


def _snug_waistband(design: Design, body: Body | None, doc: Document | None) -> Iterator[Diagnostic]:
    values = design.values
    if values["meta.upper"] or not values["meta.bottom"]:
        return
    bottom, wb, waist = values["meta.bottom"], values["meta.wb"], float(values["waistband.waist"])
    skirt2 = bottom == "Skirt2" or (bottom, values["godet-skirt.base"]) == ("GodetSkirt", "Skirt2") or \
        (bottom, values["levels-skirt.base"]) == ("SkirtLevels", "Skirt2")
    if skirt2 and values["skirt.ruffle"] > 1 and (wb is None or waist > 1):
        yield make("rule-skirt-needs-snug-waistband",
                   f"a gathered Skirt2 (skirt.ruffle = {values['skirt.ruffle']:g}) without a snug waistband "
                   "slides off the body", _loc(design, doc, "skirt.ruffle"),
                   params=["skirt.ruffle", "meta.wb", "waistband.waist"])
    circle = bottom in CIRCLE_SKIRTS or (bottom == "SkirtLevels" and values["levels-skirt.base"] in CIRCLE_SKIRTS)
    if circle and (wb is None or waist > 1 or values["waistband.width"] <= 0.25):
        length_path = "levels-skirt.length" if bottom == "SkirtLevels" else "flare-skirt.length"
        if values[length_path] > 0.5 or values["flare-skirt.suns"] > 0.75:
            yield make("rule-skirt-needs-snug-waistband",
                       f"a long or full circle skirt ({length_path} = {values[length_path]:g}, "
                       f"flare-skirt.suns = {values['flare-skirt.suns']:g}) without a snug, wide waistband "
                       "slides off the body", _loc(design, doc, length_path),
                       params=[length_path, "flare-skirt.suns", "meta.wb", "waistband.waist", "waistband.width"])


def _sleeve_angle(design: Design, body: Body | None, doc: Document | None) -> Iterator[Diagnostic]:
    values = design.values
    if body is None or values["meta.upper"] is None:
        return
    slope = body["_shoulder_incl"]
    for prefix in ("", "left."):
        if prefix and not values["left.enable_asym"]:
            continue
        if values[prefix + "sleeve.sleeveless"] or _strapless_effective(design, prefix):
            continue
        angle_path = prefix + "sleeve.sleeve_angle"
        angle = float(values[angle_path])
        if angle < slope and angle_path in design.given and angle != 10:
            yield make("rule-sleeve-angle-below-shoulder",
                       f"{angle_path} = {angle:g} is below the body's shoulder slope; it takes effect as "
                       f"{slope:.2f} deg", _loc(design, doc, angle_path), params=[angle_path, "body.shoulder_incl"],
                       value=angle, effective=slope, unit="deg")
        if values[prefix + "sleeve.standing_shoulder"] and not max(angle, slope) > slope + 5:
            path = prefix + "sleeve.standing_shoulder"
            yield make("rule-standing-shoulder-ignored",
                       f"{path} is on but the sleeve angle {max(angle, slope):.2f} deg is not more than 5 deg above "
                       f"the shoulder slope {slope:.2f} deg; it takes effect as false",
                       _loc(design, doc, path), params=[path, angle_path, "body.shoulder_incl"],
                       hint=f"raise {angle_path} above {slope + 5:.2f} deg, or turn the standing shoulder off",
                       value=True, effective=False, needed=round(slope + 5, 2), unit="deg")


def _strapless_effective(design: Design, prefix: str) -> bool:
    values = design.values
    return bool(values[prefix + "shirt.strapless"]) and values["meta.upper"] == "FittedShirt"


RULES: tuple[Rule, ...] = (
    _strapless, _asymmetry, _waistband_rise, _cuff_length, _armhole_shape, _fitted_rise,
    _lone_waistband, _snug_waistband, _sleeve_angle,
)


def apply_rules(design: Design, body: Body | None = None, doc: Document | None = None) -> list[Diagnostic]:
    """Every rule's diagnostics, plus the design-empty error and the inactive-parameter notes."""
    out: list[Diagnostic] = []
    if not design["meta.upper"] and not design["meta.bottom"] and not design["meta.wb"]:
        out.append(make("design-empty", "meta.upper, meta.wb and meta.bottom are all null: nothing to build",
                        _loc(design, doc, "meta.upper"), params=["meta.upper", "meta.bottom", "meta.wb"]))
    for rule in RULES:
        out.extend(rule(design, body, doc))
    explained = {d.location.pointer for d in out}
    out.extend(d for d in _inactive(design, doc) if d.location.pointer not in explained)
    return out


# --- which parameters the selected garment reads ----------------------------------------

def _upper(d: Design) -> bool:
    return d["meta.upper"] is not None


def _uses_bottom(d: Design, *names: str) -> bool:
    b = d["meta.bottom"]
    return b in names or (b == "GodetSkirt" and d["godet-skirt.base"] in names) or \
        (b == "SkirtLevels" and (d["levels-skirt.base"] in names or d["levels-skirt.level"] in names))


def _cuff_reads(d: Design, prefix: str, name: str) -> bool:
    cuff = d[prefix + "cuff.type"]
    return {"type": True, "top_ruffle": cuff is not None, "cuff_len": cuff is not None,
            "skirt_fraction": cuff == "CuffBandSkirt",
            "skirt_flare": cuff in ("CuffSkirt", "CuffBandSkirt"),
            "skirt_ruffle": cuff in ("CuffSkirt", "CuffBandSkirt")}[name]


def _reads(d: Design, path: str) -> tuple[bool, str]:
    """Whether the design's garment reads ``path``, and what it would need otherwise."""
    group = path.split(".")[0]
    left = group == "left"
    if left:
        if not d["left.enable_asym"] or not _upper(d):
            return False, "left.enable_asym: true and an upper garment"
        path = path[len("left."):]
    prefix = "left." if left else ""
    checks = _ACTIVITY.get(path.split(".")[0])
    if checks is None:
        return True, ""
    return checks(d, path, prefix)


def parameter_read(design: Design, path: str) -> tuple[bool, str]:
    """Whether the design's garment reads ``path`` and, if not, what it would need (the test
    behind ``param-inactive``; the design agents ask only about what is read)."""
    return _reads(design, path)


def _reads_collar(d: Design, path: str, prefix: str) -> tuple[bool, str]:
    if not _upper(d) or _strapless_effective(d, prefix):
        return False, "an upper garment that is not strapless"
    name = path.split(".", 1)[1]
    side_shape = d[prefix + ("collar.f_collar" if "f_" in name or "fc_" in name else "collar.b_collar")]
    if name.startswith("component."):
        style = d["collar.component.style"] if not d["left.enable_asym"] else None
        needs = {"component.style": (True, ""), "component.depth": (style in ("Turtle", "SimpleLapel"), "Turtle or SimpleLapel"),
                 "component.lapel_standing": (style == "SimpleLapel", "SimpleLapel"),
                 "component.hood_depth": (style == "Hood2Panels", "Hood2Panels"),
                 "component.hood_length": (style == "Hood2Panels", "Hood2Panels")}[name]
        return needs[0], f"collar.component.style: {needs[1]}"
    if name.endswith("_angle"):
        return side_shape in ("TrapezoidNeckHalf", "CircleArcNeckHalf"), "a Trapezoid or CircleArc neckline"
    if "bezier" in name:
        return side_shape == "Bezier2NeckHalf", "a Bezier2NeckHalf neckline"
    if "flip_curve" in name:
        return side_shape in ("CurvyNeckHalf", "CircleArcNeckHalf", "Bezier2NeckHalf"), \
            "a Curvy, CircleArc or Bezier2 neckline"
    return True, ""


def _reads_sleeve(d: Design, path: str, prefix: str) -> tuple[bool, str]:
    if not _upper(d) or _strapless_effective(d, prefix):
        return False, "an upper garment that is not strapless"
    name = path.split(".", 1)[1]
    sleeveless = d[prefix + "sleeve.sleeveless"]
    if name in ("sleeveless", "connecting_width"):
        return True, ""
    if name == "armhole_shape":
        return sleeveless, "sleeve.sleeveless: true"
    if name == "smoothing_coeff":
        return sleeveless and d[prefix + "sleeve.armhole_shape"] == "ArmholeAngle", \
            "a sleeveless ArmholeAngle armhole"
    if sleeveless:
        return False, "sleeve.sleeveless: false"
    if name.startswith("cuff."):
        return _cuff_reads(d, prefix + "sleeve.", name[5:]), "a sleeve.cuff.type that uses it"
    if name == "standing_shoulder_len":
        return bool(d[prefix + "sleeve.standing_shoulder"]), "sleeve.standing_shoulder: true"
    return True, ""


def _reads_shirt(d: Design, path: str, prefix: str) -> tuple[bool, str]:
    if path == "shirt.strapless":
        return _upper(d), "an upper garment"
    return d["meta.upper"] == "Shirt", "meta.upper: Shirt"


def _reads_flare(d: Design, path: str, prefix: str) -> tuple[bool, str]:
    name = path.split(".", 1)[1]
    if name.startswith("skirt-many-panels"):
        return d["meta.bottom"] == "SkirtManyPanels", "meta.bottom: SkirtManyPanels"
    if name.startswith("asymm"):
        return _uses_bottom(d, "AsymmSkirtCircle"), "an AsymmSkirtCircle"
    if name.startswith("cut."):
        if not _uses_bottom(d, "SkirtCircle", "AsymmSkirtCircle"):
            return False, "a SkirtCircle or AsymmSkirtCircle"
        return (name == "cut.add" or bool(d["flare-skirt.cut.add"])), "flare-skirt.cut.add: true"
    return _uses_bottom(d, *CIRCLE_SKIRTS), "a circle or gored skirt"


def _reads_pants(d: Design, path: str, prefix: str) -> tuple[bool, str]:
    if d["meta.bottom"] != "Pants":
        return False, "meta.bottom: Pants"
    name = path.split(".", 1)[1]
    if name.startswith("cuff."):
        return _cuff_reads(d, "pants.", name[5:]), "a pants.cuff.type that uses it"
    return True, ""


_ACTIVITY: dict[str, Callable[[Design, str, str], tuple[bool, str]]] = {
    "waistband": lambda d, p, x: (d["meta.wb"] is not None, "meta.wb set"),
    "shirt": _reads_shirt,
    "collar": _reads_collar,
    "sleeve": _reads_sleeve,
    "skirt": lambda d, p, x: (_uses_bottom(d, "Skirt2"), "a Skirt2 (or a godet/tiered skirt built on one)"),
    "flare-skirt": _reads_flare,
    "godet-skirt": lambda d, p, x: (d["meta.bottom"] == "GodetSkirt", "meta.bottom: GodetSkirt"),
    "pencil-skirt": lambda d, p, x: (_uses_bottom(d, "PencilSkirt"), "a PencilSkirt (or a godet/tiered skirt on one)"),
    "levels-skirt": lambda d, p, x: (d["meta.bottom"] == "SkirtLevels", "meta.bottom: SkirtLevels"),
    "pants": _reads_pants,
}


def _inactive(design: Design, doc: Document | None) -> Iterator[Diagnostic]:
    if design.source_format == "garmentcode":
        return  # GarmentCode files list every parameter; only hand-written sparse files are told
    for path in sorted(design.given):
        if path == "left.enable_asym":
            continue
        reads, needs = _reads(design, path)
        if not reads:
            yield make("param-inactive", f"{path} has no effect in this design (it needs {needs})",
                       _loc(design, doc, path), hint=f"remove it, or give the design {needs}",
                       param=path, needs=needs)
