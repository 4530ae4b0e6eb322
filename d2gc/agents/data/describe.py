"""Descriptions of a design, generated from its parameters through the vocabulary's labels.

A description names the garment in the words a person uses (a tee, a hoodie, a maxi circle
skirt, wide-leg trousers, a fitted-bodice dress with a pencil skirt: always enough to tell the
garment type) and a random subset of the other active parameters, each through the label
nearest to its value (:func:`d2gc.agents.vocabulary.nearest_label`) in one of several
renderings. The sentence around them comes from a *frame*; the frames are split into training
frames and held-out frames (:data:`TRAIN_FRAMES`, :data:`HELD_OUT_FRAMES`), so an evaluation
can describe unseen designs in unseen phrasing.

:func:`describe` returns the text and the parameters it mentions (the garment words count:
"shorts" mentions ``pants.length``, "hoodie" ``collar.component.style``).
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

from d2gc.inputs.params import BY_PATH, Value

TYPE_PARAMS = ("meta.upper", "meta.wb", "meta.bottom")

# What each parameter is about, as a noun phrase (the left half's rows get "left ").
NOUNS: Mapping[str, str] = {
    "waistband.waist": "waistband fit", "waistband.width": "waistband",
    "shirt.strapless": "shoulders", "shirt.length": "top length", "shirt.width": "fit",
    "shirt.flare": "hem", "collar.f_collar": "front neckline", "collar.b_collar": "back neckline",
    "collar.width": "neck opening", "collar.fc_depth": "front neckline depth",
    "collar.bc_depth": "back neckline", "collar.fc_angle": "front neckline sides",
    "collar.bc_angle": "back neckline sides", "collar.f_bezier_x": "front neckline curve point across",
    "collar.f_bezier_y": "front neckline curve point down", "collar.b_bezier_x": "back neckline curve point across",
    "collar.b_bezier_y": "back neckline curve point down", "collar.f_flip_curve": "front neckline curve",
    "collar.b_flip_curve": "back neckline curve", "collar.component.style": "collar",
    "collar.component.depth": "collar band", "collar.component.lapel_standing": "lapel back",
    "collar.component.hood_depth": "hood depth", "collar.component.hood_length": "hood height",
    "sleeve.sleeveless": "sleeves", "sleeve.armhole_shape": "armhole", "sleeve.length": "sleeves",
    "sleeve.connecting_width": "armhole depth", "sleeve.end_width": "sleeve ends", "sleeve.sleeve_angle": "sleeve angle",
    "sleeve.opening_dir_mix": "sleeve cap", "sleeve.standing_shoulder": "shoulders",
    "sleeve.standing_shoulder_len": "shoulder shelf", "sleeve.connect_ruffle": "sleeve cap",
    "sleeve.smoothing_coeff": "armhole turn", "sleeve.cuff.type": "sleeve cuffs",
    "sleeve.cuff.top_ruffle": "sleeve gathering at the cuff", "sleeve.cuff.cuff_len": "sleeve cuffs",
    "sleeve.cuff.skirt_fraction": "cuff frill share", "sleeve.cuff.skirt_flare": "cuff frill",
    "sleeve.cuff.skirt_ruffle": "cuff frill top", "left.enable_asym": "top",
    "skirt.length": "skirt length", "skirt.rise": "skirt waist", "skirt.ruffle": "skirt waist gathering",
    "skirt.bottom_cut": "side slit", "skirt.flare": "skirt hem",
    "flare-skirt.length": "skirt length", "flare-skirt.rise": "skirt waist", "flare-skirt.suns": "skirt fullness",
    "flare-skirt.skirt-many-panels.n_panels": "gores", "flare-skirt.skirt-many-panels.panel_curve": "gore hems",
    "flare-skirt.asymm.front_length": "front hem", "flare-skirt.cut.add": "hem opening",
    "flare-skirt.cut.depth": "hem opening depth", "flare-skirt.cut.width": "hem opening width",
    "flare-skirt.cut.place": "hem opening", "godet-skirt.base": "base skirt", "godet-skirt.insert_w": "godets",
    "godet-skirt.insert_depth": "godet height", "godet-skirt.num_inserts": "godets",
    "godet-skirt.cuts_distance": "godet spacing", "pencil-skirt.length": "skirt length",
    "pencil-skirt.rise": "skirt waist", "pencil-skirt.flare": "skirt hem", "pencil-skirt.low_angle": "hem",
    "pencil-skirt.front_slit": "front slit", "pencil-skirt.back_slit": "back slit",
    "pencil-skirt.left_slit": "left side slit", "pencil-skirt.right_slit": "right side slit",
    "pencil-skirt.style_side_cut": "side cut-out", "levels-skirt.base": "top tier",
    "levels-skirt.level": "added tiers", "levels-skirt.num_levels": "tiers", "levels-skirt.level_ruffle": "tiers",
    "levels-skirt.length": "skirt length", "levels-skirt.rise": "skirt waist",
    "levels-skirt.base_length_frac": "top tier length", "pants.length": "leg length", "pants.width": "legs",
    "pants.flare": "leg shape", "pants.rise": "rise", "pants.cuff.type": "leg cuffs",
    "pants.cuff.top_ruffle": "leg gathering at the cuff", "pants.cuff.cuff_len": "leg cuffs",
    "pants.cuff.skirt_fraction": "leg cuff frill share", "pants.cuff.skirt_flare": "leg cuff frill",
    "pants.cuff.skirt_ruffle": "leg cuff frill top",
}


def noun(path: str) -> str:
    if path in NOUNS:
        return NOUNS[path]
    if path.startswith("left."):
        return "left " + NOUNS[path[len("left."):]].replace("sleeves", "sleeve")
    return NOUNS[path]


@dataclass(frozen=True)
class Described:
    text: str
    mentioned: frozenset[str]
    frame: str


# --- the garment, in the words a person uses ---------------------------------------------------

Labels = Callable[[str], "object"]  # path -> the nearest Label of the design's value


def _pick(rng: random.Random, *options: str) -> str:
    return rng.choice(options)


def _top_adjective(values: Mapping[str, Value], label: Labels, rng: random.Random, said: set[str]) -> str:
    """An adjective a person puts before a loose top: oversized, boxy, cropped."""
    if rng.random() > 0.3:
        return ""
    width, length = label("shirt.width").name, label("shirt.length").name
    if width in ("oversized", "relaxed") and rng.random() < 0.5:
        said.add("shirt.width")
        return ("oversized " if width == "oversized" else "relaxed ") if rng.random() < 0.8 else "boxy "
    if length == "cropped":
        said.add("shirt.length")
        return _pick(rng, "cropped ", "crop ")
    return ""


def _top_word(values: Mapping[str, Value], label: Labels, rng: random.Random, said: set[str],
              in_dress: bool) -> str:
    upper = values["meta.upper"]
    asym = values["left.enable_asym"] and rng.random() < 0.7
    lead = ""
    if asym:
        said.add("left.enable_asym")
        lead = _pick(rng, "asymmetric ", "one-shoulder ", "asymmetric ") if upper else ""
    if upper == "FittedShirt":
        if values["shirt.strapless"] and rng.random() < 0.8:
            said.add("shirt.strapless")
            word = _pick(rng, "strapless bodice", "bustier", "corset top", "strapless fitted bodice", "bandeau bodice")
        else:
            word = _pick(rng, "fitted bodice", "fitted top", "darted bodice", "bodice", "fitted, darted top")
        return lead + word
    lead += _top_adjective(values, label, rng, said)
    if values["collar.component.style"] == "Hood2Panels" and rng.random() < 0.8:
        said.add("collar.component.style")
        if values["sleeve.sleeveless"] and rng.random() < 0.6:
            said.add("sleeve.sleeveless")
            lead += "sleeveless "
        return lead + _pick(rng, "hoodie", "hooded top", "hooded sweatshirt", "hoodie")
    if values["sleeve.sleeveless"] and rng.random() < 0.7:
        said.add("sleeve.sleeveless")
        return lead + _pick(rng, "tank top", "sleeveless top", "sleeveless shirt", "vest top", "sleeveless tee")
    length = label("shirt.length").name
    if not in_dress and values["meta.bottom"] is None and length in ("tunic", "knee", "long", "mid-thigh") \
            and rng.random() < 0.6:
        said.add("shirt.length")
        word = {"tunic": "tunic", "mid-thigh": "t-shirt dress", "knee": "shirt dress", "long": "long shirt dress"}[length]
        return lead + word
    sleeve = label("sleeve.length").name if not values["sleeve.sleeveless"] else ""
    if sleeve in ("long", "extra-long") and rng.random() < 0.5:
        said.add("sleeve.length")
        return lead + _pick(rng, "long-sleeve tee", "long-sleeved top", "long-sleeved shirt", "sweatshirt")
    if sleeve in ("short", "cap") and rng.random() < 0.4:
        said.add("sleeve.length")
        return lead + _pick(rng, "short-sleeve tee", "short-sleeved t-shirt", "short-sleeved top")
    return lead + _pick(rng, "tee", "t-shirt", "top", "shirt", "loose top", "blouse", "loose shirt")


_SKIRT_LENGTH_PARAM = {
    "SkirtCircle": "flare-skirt.length", "AsymmSkirtCircle": "flare-skirt.length",
    "SkirtManyPanels": "flare-skirt.length", "Skirt2": "skirt.length", "PencilSkirt": "pencil-skirt.length",
    "SkirtLevels": "levels-skirt.length",
}
_LENGTH_WORDS = {
    "micro": ("micro", "micro-mini"), "mini": ("mini",), "above-knee": ("above-the-knee", "above-knee"),
    "knee": ("knee-length", "knee length"), "midi": ("midi", "mid-calf"), "ankle": ("ankle-length", "maxi"),
    "floor": ("floor-length", "maxi"), "maxi": ("maxi", "floor-length"),
}
_SKIRT_WORDS = {
    "SkirtCircle": ("circle skirt", "skater skirt", "flared circle skirt", "full circle skirt"),
    "AsymmSkirtCircle": ("high-low skirt", "asymmetric circle skirt", "high-low circle skirt"),
    "GodetSkirt": ("godet skirt", "mermaid skirt with godets", "trumpet skirt with godets", "skirt with godet inserts"),
    "Skirt2": ("gathered skirt", "dirndl skirt", "two-panel gathered skirt", "gathered two-panel skirt"),
    "SkirtManyPanels": ("gored skirt", "panelled gored skirt", "multi-panel gored skirt"),
    "PencilSkirt": ("pencil skirt", "sheath skirt", "fitted pencil skirt"),
    "SkirtLevels": ("tiered skirt", "ruffled tiered skirt", "layered tiered skirt"),
}


def _skirt_length_param(values: Mapping[str, Value]) -> str | None:
    bottom = values["meta.bottom"]
    if bottom == "GodetSkirt":
        return "pencil-skirt.length" if values["godet-skirt.base"] == "PencilSkirt" else "skirt.length"
    return _SKIRT_LENGTH_PARAM.get(bottom)


def _bottom_word(values: Mapping[str, Value], label: Labels, rng: random.Random, said: set[str]) -> str:
    bottom = values["meta.bottom"]
    if bottom == "Pants":
        length = label("pants.length").name
        if length in ("shorts", "bermuda") and rng.random() < 0.8:
            said.add("pants.length")
            noun_ = "shorts" if length == "shorts" else _pick(rng, "bermuda shorts", "knee-length shorts")
        elif length == "capri" and rng.random() < 0.7:
            said.add("pants.length")
            noun_ = _pick(rng, "capri pants", "cropped trousers", "capris")
        elif values["pants.cuff.type"] == "CuffBand" and rng.random() < 0.4:
            said.add("pants.cuff.type")
            noun_ = _pick(rng, "joggers", "jogging pants", "cuffed joggers")
        else:
            noun_ = _pick(rng, "trousers", "pants", "slacks", "trousers")
            if length in ("ankle", "full") and rng.random() < 0.4:
                said.add("pants.length")
                noun_ = ("ankle-length " if length == "ankle" else _pick(rng, "full-length ", "long ")) + noun_
        if label("pants.rise").name == "low-rise" and rng.random() < 0.3:
            said.add("pants.rise")
            noun_ = "low-rise " + noun_
        if label("pants.width").name == "fitted" and rng.random() < 0.3:
            said.add("pants.width")
            return _pick(rng, "slim ", "skinny ", "fitted ") + noun_
        if label("pants.width").name == "wide" and rng.random() < 0.5:
            said.add("pants.width")
            return _pick(rng, "wide-leg ", "palazzo ", "wide ") + noun_
        if label("pants.flare").name == "flared" and rng.random() < 0.5:
            said.add("pants.flare")
            return _pick(rng, "flared ", "bell-bottom ") + noun_
        return noun_
    word = rng.choice(_SKIRT_WORDS[bottom])
    if bottom == "PencilSkirt" and label("pencil-skirt.flare").name in ("a-line", "wide-a-line") and rng.random() < 0.6:
        said.add("pencil-skirt.flare")
        word = _pick(rng, "A-line skirt", "a-line skirt")
    length_param = _skirt_length_param(values)
    if length_param and rng.random() < 0.6:
        said.add(length_param)
        word = rng.choice(_LENGTH_WORDS[label(length_param).name]) + " " + word
    return word


_WAISTBANDS = {
    "StraightWB": ("straight waistband", "straight waist band", "rectangular waistband", "plain straight waistband"),
    "FittedWB": ("fitted waistband", "contoured waistband", "curved, shaped waistband", "hip-shaped waistband"),
}


_PLURALS = ("shorts", "trousers", "pants", "slacks", "capris", "bell-bottoms", "joggers")


def _article(phrase: str, rng: random.Random | None = None) -> str:
    if phrase.endswith(_PLURALS):
        return "a pair of " + phrase if rng is not None and rng.random() < 0.25 else phrase
    return ("an " if phrase[0] in "aeiouAEIOU" else "a ") + phrase


def garment_phrase(values: Mapping[str, Value], label: Labels, rng: random.Random, said: set[str]) -> str:
    """The garment's name, enough to tell (meta.upper, meta.wb, meta.bottom)."""
    upper, wb, bottom = (values[p] for p in TYPE_PARAMS)
    said.update(TYPE_PARAMS)
    band = rng.choice(_WAISTBANDS[wb]) if wb else ""
    if upper and bottom and bottom != "Pants":
        top = _top_word(values, label, rng, said, in_dress=True)
        skirt = _bottom_word(values, label, rng, said)
        phrase = rng.choice((
            f"dress with {_article(top)} and {_article(skirt)}",
            f"{top} dress with {_article(skirt)}",
            f"dress: {_article(top)} over {_article(skirt)}",
        ))
        return _article(phrase) + (f", joined by {_article(band)}" if band else "")
    if upper and bottom == "Pants":
        top = _top_word(values, label, rng, said, in_dress=True)
        legs = _bottom_word(values, label, rng, said)
        phrase = rng.choice((f"a jumpsuit with {_article(top)} and {legs}", f"{_article(top + ' jumpsuit')} with {legs}",
                             f"{_article(top)} joined to {legs}"))
        return phrase + (f" at {_article(band)}" if band else "")
    if upper:
        top = _top_word(values, label, rng, said, in_dress=False)
        return _article(top) + (f" with {_article(band)} at the hem" if band else "")
    if bottom:
        lower = _bottom_word(values, label, rng, said)
        return _article(lower, rng) + (f" with {_article(band)}" if band else "")
    return rng.choice((f"just {_article(band)}", f"{_article(band)} on its own", f"a waistband alone, {band}"))


# --- the attributes -----------------------------------------------------------------------------

def _short(text: str) -> str:
    head = text.split(",")[0].strip()
    for article in ("a ", "an "):
        if head.startswith(article):
            head = head[len(article):]
    return head


def _names_part(what: str, text: str) -> bool:
    words = set(text.lower().replace(",", " ").split())
    return any(w.rstrip("s") in {x.rstrip("s") for x in words} for w in what.split() if len(w) > 3)


_SLEEVE_LENGTH_WORDS = {"cap": "cap", "short": "short", "elbow": "elbow-length", "three-quarter": "three-quarter",
                        "long": "long", "extra-long": "extra-long"}
_SLEEVE_STYLE_WORDS = {("sleeve.end_width", "bell"): "bell", ("sleeve.end_width", "wide"): "wide",
                       ("sleeve.end_width", "tight"): "fitted", ("sleeve.connect_ruffle", "puff"): "puff",
                       ("sleeve.connect_ruffle", "full-puff"): "big puff"}


def sleeve_phrase(chosen: list[str], label: Labels, rng: random.Random) -> tuple[str, list[str]] | None:
    """"long bell sleeves", "elbow-length puff sleeves": the sleeve length (and a style) in one phrase."""
    if "sleeve.length" not in chosen or rng.random() < 0.4:
        return None
    words, used = [_SLEEVE_LENGTH_WORDS[label("sleeve.length").name]], ["sleeve.length"]
    for path in ("sleeve.end_width", "sleeve.connect_ruffle"):
        style = _SLEEVE_STYLE_WORDS.get((path, label(path).name)) if path in chosen else None
        if style:
            words.append(style)
            used.append(path)
            break
    return " ".join(words) + " sleeves", used


def attribute_phrase(path: str, label, rng: random.Random) -> str:
    """One mention of a parameter through its label, in one of several renderings."""
    what, text = noun(path), label.text
    if _names_part(what, text) and rng.random() < 0.6:
        return text  # the label names its part already: "a V neckline", "cap sleeves"
    return rng.choice((
        f"{what}: {text}",
        f"{_short(text)} {what}",
        f"{what} {_short(text)}",
        f"{text} {what}",
    ))


# --- frames ---------------------------------------------------------------------------------------

Frame = Callable[[str, list[str], random.Random], str]


def _join(items: list[str], rng: random.Random, last: str = " and ") -> str:
    if not items:
        return ""
    if len(items) == 1:
        return items[0]
    return ", ".join(items[:-1]) + last + items[-1]


def _cap(text: str) -> str:
    return text[:1].upper() + text[1:]


def _with(garment: str, attrs: list[str], rng: random.Random) -> str:
    joiner = "; also " if " with " in garment else " with "
    return _cap(garment + (joiner + _join(attrs, rng) if attrs else "") + ".")


def _colon(garment: str, attrs: list[str], rng: random.Random) -> str:
    return _cap(garment + (": " + "; ".join(attrs) if attrs else ""))


def _want(garment: str, attrs: list[str], rng: random.Random) -> str:
    return "I want " + garment + (", " + _join(attrs, rng) if attrs else "") + "."


def _make(garment: str, attrs: list[str], rng: random.Random) -> str:
    return "Make " + garment + (" with " + _join(attrs, rng) if attrs else "") + "."


def _bare(garment: str, attrs: list[str], rng: random.Random) -> str:
    return ", ".join([garment] + attrs)


def _list(garment: str, attrs: list[str], rng: random.Random) -> str:
    return "garment: " + garment + "".join("; " + a for a in attrs)


def _design(garment: str, attrs: list[str], rng: random.Random) -> str:
    return "Design " + garment + (". It has " + _join(attrs, rng) if attrs else "") + "."


def _sew(garment: str, attrs: list[str], rng: random.Random) -> str:
    return "Sewing pattern for " + garment + (" (" + ", ".join(attrs) + ")" if attrs else "")


# held out: never seen in training
def _looking(garment: str, attrs: list[str], rng: random.Random) -> str:
    return "Looking for " + garment + (" that has " + _join(attrs, rng) if attrs else "") + "."


def _could(garment: str, attrs: list[str], rng: random.Random) -> str:
    return "Could you draft " + garment + (" featuring " + _join(attrs, rng, " plus ") if attrs else "") + "?"


def _dash(garment: str, attrs: list[str], rng: random.Random) -> str:
    return _cap(garment) + (" - " + " / ".join(attrs) if attrs else "")


def _need(garment: str, attrs: list[str], rng: random.Random) -> str:
    return "I need " + garment + (". Details: " + ", ".join(attrs) if attrs else "") + "."


TRAIN_FRAMES: Mapping[str, Frame] = {
    "with": _with, "colon": _colon, "want": _want, "make": _make, "bare": _bare, "list": _list,
    "design": _design, "sew": _sew,
}
HELD_OUT_FRAMES: Mapping[str, Frame] = {"looking": _looking, "could": _could, "dash": _dash, "need": _need}


def _mention_count(rng: random.Random, available: int) -> int:
    wanted = rng.choices((0, 1, 2, 3, 4, 5, 6, 8), (1, 3, 4, 4, 3, 2, 2, 1))[0]
    return min(wanted, available)


def describe(values: Mapping[str, Value], active: Sequence[str], label: Labels, rng: random.Random,
             frames: Mapping[str, Frame] = TRAIN_FRAMES) -> Described:
    """One description of a design: ``label(path)`` gives the label nearest its value (on its
    body); ``active`` the parameters its garment reads; ``frames`` the sentence frames to draw from."""
    said: set[str] = set()
    garment = garment_phrase(values, label, rng, said)
    candidates = [p for p in active if p not in said and p in BY_PATH and p not in TYPE_PARAMS
                  and _noun_known(p)]
    chosen = _weighted_sample(rng, candidates, _mention_count(rng, len(candidates)))
    attrs = []
    merged = sleeve_phrase(chosen, label, rng)
    if merged is not None:
        attrs.append(merged[0])
    attrs += [attribute_phrase(path, label(path), rng) for path in chosen if not merged or path not in merged[1]]
    rng.shuffle(attrs)
    name = rng.choice(sorted(frames))
    text = frames[name](garment, attrs, rng)
    return Described(text, frozenset(said | set(chosen)), name)


# fine controls a person rarely names: mentioned a fifth as often as the rest
_RARELY_NAMED = ("bezier", "_angle", "flip_curve", "smoothing_coeff", "opening_dir_mix", "cut.place",
                 "skirt_fraction", "skirt_ruffle", "cuts_distance")


def _weight(path: str) -> float:
    return 0.2 if any(part in path for part in _RARELY_NAMED) else 1.0


def _weighted_sample(rng: random.Random, items: list[str], k: int) -> list[str]:
    """k distinct items, drawn with :func:`_weight` (Efraimidis-Spirakis keys)."""
    keyed = sorted(items, key=lambda item: rng.random() ** (1.0 / _weight(item)), reverse=True)
    return keyed[:k]


def _noun_known(path: str) -> bool:
    return (path[len("left."):] if path.startswith("left.") else path) in NOUNS or path in NOUNS
