"""Descriptive labels for the design parameters: a column of the parameter table, joined by path.

A person (or a language model) describes a sleeve as "three-quarter", not as 0.7 of the arm;
GarmentCode's design-understanding agent answers multiple-choice questions with such labels
far better than it estimates numbers. Each row gives the question asked about a parameter and
its labels: a short slug, the words a person uses, and the value it stands for.

A label's value is either written in the parameter's own unit, or, for lengths a person
measures in centimetres (a 5 cm cuff, a 3 cm waistband), in cm, converted through the body the
design is made for (``cm / body.X`` for a parameter measured as a fraction of ``body.X``) and
kept inside the parameter's range. Every value lies inside d2gc's range (a test checks them
all, on small and large bodies).

The ``left.*`` rows (the left half of an asymmetric top) share the right half's question and
labels; a label whose value falls outside a left row's own range is left out there.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

from d2gc.inputs.body import Body, default_body
from d2gc.inputs.params import BY_PATH, PARAMS, Kind, Param, Value

#: options d2gc cannot build (the reference gives no geometry for them): offered by no label
UNBUILDABLE: Mapping[str, tuple[Value, ...]] = MappingProxyType({
    "pencil-skirt.style_side_cut": ("SIGGRAPH_logo",),  # an SVG outline GarmentCode ships, not its curves
})
LABEL_NAME = re.compile(r"^[a-z0-9]+(-[a-z0-9]+)*$")
UNSURE = "unsure"  # the answer every question accepts: the parameter keeps its default
LEFT_PREFIX = "left."
LEFT_QUESTION = "Left half of the asymmetric top: "
DECIMALS = 3  # a converted value is rounded to 1/1000 of the parameter's unit


@dataclass(frozen=True, slots=True)
class LabelSpec:
    """One option of a question: ``value`` in the parameter's unit, or ``cm`` (converted
    through the body)."""

    name: str
    text: str
    value: Value = None
    cm: float | None = None


@dataclass(frozen=True, slots=True)
class LabelRow:
    question: str
    labels: tuple[LabelSpec, ...]


def v(name: str, value: Value, text: str) -> LabelSpec:
    return LabelSpec(name, text, value=value)


def cm(name: str, length_cm: float, text: str) -> LabelSpec:
    return LabelSpec(name, text, cm=length_cm)


def _row(question: str, *labels: LabelSpec) -> LabelRow:
    return LabelRow(question, labels)


_CUFF_TYPES = (
    v("none", None, "no cuff: the sleeve end is simply hemmed"),
    v("band", "CuffBand", "a straight cuff band (cuffs, cuffed)"),
    v("flared", "CuffSkirt", "a flared, ruffle-like cuff"),
    v("band-and-flare", "CuffBandSkirt", "a band with a flared frill below it"),
)
_NECKLINES = (
    v("round", "CircleNeckHalf", "a round (crew or scoop) neckline"),
    v("curvy", "CurvyNeckHalf", "a softly curved, sweetheart-like neckline"),
    v("v-neck", "VNeckHalf", "a V neckline"),
    v("square", "SquareNeckHalf", "a square neckline"),
    v("trapezoid", "TrapezoidNeckHalf", "a trapezoid neckline with slanted straight sides"),
    v("arc", "CircleArcNeckHalf", "a neckline whose sides are circle arcs"),
    v("free-curve", "Bezier2NeckHalf", "a free curved neckline (a Bezier curve)"),
)
_RISE = (
    v("natural-waist", 1.0, "sits at the natural waist (high rise)"),
    v("mid-rise", 0.8, "sits a little below the waist (mid rise)"),
    v("low-rise", 0.6, "sits low, near the hips (low rise)"),
)
_GATHER = (
    v("flat", 1.0, "flat, no gathering"),
    v("light", 1.25, "lightly gathered"),
    v("full", 1.5, "fully gathered"),
)
_CUFF_SPLIT = (
    v("mostly-band", 0.25, "mostly band, a short frill"),
    v("half", 0.5, "half band, half frill"),
    v("mostly-frill", 0.75, "a short band, mostly frill"),
)
_CUFF_FLARE = (
    v("slight", 1.2, "slightly flared"),
    v("flared", 1.5, "flared"),
    v("very-flared", 1.9, "very flared"),
)
_SLITS = (
    v("none", 0.0, "no slit"),
    v("short", 0.2, "a short slit"),
    v("medium", 0.4, "a slit to about mid-length"),
    v("high", 0.6, "a high slit"),
)
_SKIRT_LENGTH = (
    v("micro", 0.0, "ends at the hips"),
    v("mini", 0.2, "a mini, upper thigh"),
    v("above-knee", 0.35, "just above the knee"),
    v("knee", 0.45, "knee length"),
    v("midi", 0.65, "midi, mid-calf"),
    v("ankle", 0.8, "ankle length"),
    v("floor", 0.9, "floor length, maxi"),
)
_NARROW_SKIRT_LENGTH = (
    v("mini", 0.2, "a mini, upper thigh"),
    v("above-knee", 0.35, "just above the knee"),
    v("knee", 0.45, "knee length"),
    v("midi", 0.6, "midi, mid-calf"),
    v("ankle", 0.85, "ankle length (floor, maxi)"),
)
_SKIRT_BASES = {
    "Skirt2": v("gathered", "Skirt2", "a straight, gathered two-panel skirt"),
    "PencilSkirt": v("pencil", "PencilSkirt", "a fitted pencil skirt"),
    "SkirtCircle": v("circle", "SkirtCircle", "a circle skirt"),
    "AsymmSkirtCircle": v("high-low", "AsymmSkirtCircle", "a high-low circle skirt, shorter in front"),
}
_BEZIER = (
    v("near", 0.15, "close to the start of the neckline box"),
    v("low-middle", 0.3, "a third of the way across"),
    v("middle", 0.55, "about the middle"),
    v("far", 0.8, "close to the far side of the neckline box"),
)
_NECK_ANGLE = (
    v("inward", 75, "sides slanting inward"),
    v("straight", 90, "straight sides"),
    v("slightly-outward", 95, "sides slanting slightly outward"),
    v("outward", 105, "sides slanting outward"),
)
_COUNT_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
                "eleven", "twelve", "thirteen", "fourteen", "fifteen")


def _counts(*counts: int, what: str) -> tuple[LabelSpec, ...]:
    return tuple(v(_COUNT_WORDS[n], n, f"{n} {what}") for n in counts)


_ROWS: dict[str, LabelRow] = {
    "meta.upper": _row(
        "Is there an upper garment (a top or the bodice of a dress), and which kind?",
        v("none", None, "no top: only a skirt or pants"),
        v("fitted-bodice", "FittedShirt", "a fitted, darted bodice that ends at the waist (a fitted top, "
          "a dress, a corset-like or strapless top)"),
        v("shirt", "Shirt", "a loose top (top, t-shirt, tank top, blouse, shirt, sweatshirt, hoodie, tunic, "
          "shirt dress)")),
    "meta.wb": _row(
        "Is there a waistband, and which kind?",
        v("none", None, "no waistband"),
        v("straight", "StraightWB", "a straight waistband"),
        v("fitted", "FittedWB", "a curved waistband shaped to the hips")),
    "meta.bottom": _row(
        "Is there a lower garment (a skirt, pants, or the skirt of a dress), and which kind?",
        v("none", None, "no lower garment"),
        v("circle-skirt", "SkirtCircle", "a circle or flared skirt (skater, full circle)"),
        v("high-low-skirt", "AsymmSkirtCircle", "an asymmetric circle skirt, shorter in front (high-low)"),
        v("godet-skirt", "GodetSkirt", "a skirt with triangular godet inserts (mermaid, trumpet)"),
        v("pants", "Pants", "pants, trousers, jeans, joggers or shorts"),
        v("gathered-skirt", "Skirt2", "a straight or gathered two-panel skirt (skirt, dirndl, straight skirt)"),
        v("gored-skirt", "SkirtManyPanels", "a gored skirt of many panels"),
        v("pencil-skirt", "PencilSkirt", "a fitted pencil, sheath or A-line skirt"),
        v("tiered-skirt", "SkirtLevels", "a tiered skirt (layers of ruffles)")),
    "waistband.waist": _row(
        "How tight is the waistband?",
        v("snug", 1.0, "snug at the waist"), v("relaxed", 1.15, "relaxed"),
        v("loose", 1.5, "loose"), v("very-loose", 1.9, "very loose, elastic-gathered look")),
    "waistband.width": _row(
        "How wide (tall) is the waistband?",
        cm("narrow", 3, "narrow, about 3 cm"), cm("regular", 5, "regular, about 5 cm"),
        cm("wide", 8, "wide, about 8 cm"), cm("corset", 15, "very wide, corset-like, about 15 cm")),
    "shirt.strapless": _row(
        "Is the top strapless (no shoulders, held at the bust)?",
        v("with-shoulders", False, "has shoulders or straps"), v("strapless", True, "strapless, bandeau or tube top")),
    "shirt.length": _row(
        "How long is the loose top, from the neck?",
        v("cropped", 0.7, "cropped, above the waist"), v("waist", 1.0, "ends at the waist"),
        v("hip", 1.25, "hip length, a regular shirt"), v("tunic", 1.6, "a long tunic, below the hips"),
        v("mid-thigh", 2.0, "mid-thigh, a mini dress"), v("knee", 2.6, "knee length, a shirt dress"),
        v("long", 3.3, "a long dress, below the knee")),
    "shirt.width": _row(
        "How roomy is the loose top around the chest?",
        v("fitted", 1.0, "close-fitting"), v("regular", 1.05, "regular fit"),
        v("relaxed", 1.15, "relaxed"), v("oversized", 1.3, "oversized, boxy")),
    "shirt.flare": _row(
        "How does the loose top's hem compare with its chest?",
        v("tapered", 0.8, "tapered in at the hem"), v("straight", 1.0, "straight"),
        v("a-line", 1.25, "A-line, slightly flared"), v("flared", 1.5, "flared, trapeze")),
    "collar.f_collar": _row("What shape is the front neckline?", *_NECKLINES),
    "collar.b_collar": _row("What shape is the back neckline?", *_NECKLINES),
    "collar.width": _row(
        "How wide is the neck opening?",
        v("close", -0.2, "close to the neck"), v("regular", 0.2, "regular"),
        v("wide", 0.5, "wide"), v("off-shoulder", 0.85, "very wide, boat neck, near the shoulders")),
    "collar.fc_depth": _row(
        "How deep is the front neckline?",
        v("high", 0.3, "high, close to the throat"), v("regular", 0.4, "regular"),
        v("low", 0.7, "low"), v("deep", 1.0, "deep, down to the bust line"),
        v("plunging", 1.15, "plunging, below the bust")),
    "collar.bc_depth": _row(
        "How deep is the back neckline?",
        v("high", 0.0, "high at the back"), v("low", 0.4, "lowered"),
        v("deep", 0.7, "deep, to the shoulder blades"), v("open-back", 1.0, "an open back")),
    "collar.fc_angle": _row("How are the sides of the front neckline slanted?", *_NECK_ANGLE),
    "collar.bc_angle": _row("How are the sides of the back neckline slanted?", *_NECK_ANGLE),
    "collar.f_bezier_x": _row("Free-curve front neckline: where across is its control point?", *_BEZIER),
    "collar.f_bezier_y": _row("Free-curve front neckline: where down is its control point?", *_BEZIER),
    "collar.b_bezier_x": _row("Free-curve back neckline: where across is its control point?", *_BEZIER),
    "collar.b_bezier_y": _row("Free-curve back neckline: where down is its control point?", *_BEZIER),
    "collar.f_flip_curve": _row(
        "Does the front neckline curve the usual way, or bend the other way?",
        v("usual", False, "curves the usual way"), v("flipped", True, "bends the other way")),
    "collar.b_flip_curve": _row(
        "Does the back neckline curve the usual way, or bend the other way?",
        v("usual", False, "curves the usual way"), v("flipped", True, "bends the other way")),
    "collar.component.style": _row(
        "Is there a collar piece or a hood sewn to the neckline?",
        v("none", None, "none: just the neckline cut"), v("turtleneck", "Turtle", "a turtleneck or mock-neck band"),
        v("lapel", "SimpleLapel", "a lapel collar"), v("hood", "Hood2Panels", "a hood (hooded, a hoodie)")),
    "collar.component.depth": _row(
        "How tall is the collar band (or how wide is the lapel)?",
        v("narrow", 3, "narrow, about 3 cm"), v("medium", 5, "medium, about 5 cm"),
        v("wide", 7, "wide, about 7 cm")),
    "collar.component.lapel_standing": _row(
        "Does the lapel's back piece fold over, or stand up?",
        v("fold-over", False, "folds over"), v("standing", True, "a standing band")),
    "collar.component.hood_depth": _row(
        "How deep (front to back) is the hood?",
        v("snug", 1.0, "snug"), v("roomy", 1.4, "roomy"), v("deep", 1.8, "very deep")),
    "collar.component.hood_length": _row(
        "How tall is the hood?",
        v("close", 1.0, "close to the head"), v("regular", 1.2, "regular"), v("tall", 1.45, "tall, pointed")),
    "sleeve.sleeveless": _row(
        "Does the top have sleeves?",
        v("sleeves", False, "has sleeves (sleeved, short-sleeved, long-sleeved)"), v("sleeveless", True, "sleeveless (tank, vest, sleeveless dress)")),
    "sleeve.armhole_shape": _row(
        "Sleeveless top: what shape is the armhole?",
        v("square", "ArmholeSquare", "a square armhole"), v("angled", "ArmholeAngle", "an angled armhole"),
        v("curved", "ArmholeCurve", "a curved armhole")),
    "sleeve.length": _row(
        "How long are the sleeves?",
        v("cap", 0.1, "cap sleeves"), v("short", 0.25, "short sleeves, t-shirt length"),
        v("elbow", 0.5, "elbow length"), v("three-quarter", 0.7, "three-quarter length"),
        v("long", 1.0, "long, to the wrist"), v("extra-long", 1.15, "extra long, over the hand")),
    "sleeve.connecting_width": _row(
        "How deep is the armhole?",
        v("high", 0.0, "high, close to the armpit"), v("regular", 0.2, "regular"),
        v("deep", 0.6, "deep"), v("very-deep", 1.2, "very deep, batwing or dolman")),
    "sleeve.end_width": _row(
        "How wide is the sleeve at its end?",
        v("tight", 0.5, "tight, narrowing to the end"), v("straight", 1.0, "straight"),
        v("wide", 1.4, "wide"), v("bell", 1.9, "a bell sleeve, very wide")),
    "sleeve.sleeve_angle": _row(
        "At what angle do the sleeves leave the shoulder?",
        v("down", 10, "hanging down, following the shoulder"), v("slightly-raised", 25, "slightly raised"),
        v("raised", 40, "raised"), v("horizontal", 50, "nearly horizontal, a T shape")),
    "sleeve.opening_dir_mix": _row(
        "How does the sleeve cap meet the armhole?",
        v("downward", -0.5, "tilted downward"), v("neutral", 0.1, "neutral"), v("sideways", 0.5, "tilted sideways")),
    "sleeve.standing_shoulder": _row(
        "Are the shoulders square and standing (a shelf at the sleeve top)?",
        v("natural", False, "natural shoulders"), v("standing", True, "square, standing shoulders")),
    "sleeve.standing_shoulder_len": _row(
        "How long is the standing shoulder's shelf?",
        v("short", 4.0, "short, about 4 cm"), v("medium", 6.0, "medium, about 6 cm"),
        v("long", 9.0, "long, about 9 cm")),
    "sleeve.connect_ruffle": _row(
        "Is the sleeve cap gathered (a puff sleeve)?",
        v("flat", 1.0, "flat"), v("slight", 1.3, "slightly gathered"),
        v("puff", 1.7, "a puff sleeve"), v("full-puff", 2.0, "a full puff sleeve")),
    "sleeve.smoothing_coeff": _row(
        "Angled armhole: where does it turn?",
        v("early", 0.1, "turns early"), v("middle", 0.25, "turns halfway"), v("late", 0.4, "turns late")),
    "sleeve.cuff.type": _row("Is there a cuff at the end of the sleeves, and which kind?", *_CUFF_TYPES),
    "sleeve.cuff.top_ruffle": _row(
        "How much is the sleeve gathered into its cuff?",
        v("flat", 1.0, "not gathered"), v("gathered", 1.5, "gathered"),
        v("full", 2.0, "fully gathered"), v("very-full", 2.6, "very full, a bishop sleeve")),
    "sleeve.cuff.cuff_len": _row(
        "How long is the sleeve cuff?",
        cm("narrow", 4, "narrow, about 4 cm"), cm("medium", 7, "medium, about 7 cm"),
        cm("deep", 12, "deep, about 12 cm"), cm("gauntlet", 20, "very long, about 20 cm")),
    "sleeve.cuff.skirt_fraction": _row("Band-and-frill sleeve cuff: how much of it is frill?", *_CUFF_SPLIT),
    "sleeve.cuff.skirt_flare": _row("How flared is the sleeve cuff's frill?", *_CUFF_FLARE),
    "sleeve.cuff.skirt_ruffle": _row("How gathered is the top of the sleeve cuff's frill?", *_GATHER),
    "left.enable_asym": _row(
        "Is the top asymmetric (the left half different from the right, e.g. one-shoulder)?",
        v("symmetric", False, "symmetric"), v("asymmetric", True, "asymmetric, one-shoulder")),
    "skirt.length": _row("How long is the skirt?", *_SKIRT_LENGTH),
    "skirt.rise": _row("Where does the skirt's top sit?", *_RISE),
    "skirt.ruffle": _row(
        "How gathered is the skirt at the waist?",
        v("flat", 1.0, "flat, not gathered"), v("light", 1.3, "lightly gathered"),
        v("gathered", 1.6, "gathered"), v("full", 2.0, "fully gathered, dirndl")),
    "skirt.bottom_cut": _row(
        "Is there a side slit at the skirt's hem?",
        v("none", 0.0, "no slit"), v("short", 0.2, "a short slit"), v("long", 0.5, "a long slit")),
    "skirt.flare": _row(
        "How much does the skirt widen at the hem?",
        v("straight", 0, "straight"), v("slight", 5, "slightly, about 5 cm each side"),
        v("a-line", 12, "an A-line, about 12 cm each side"), v("wide", 20, "wide, about 20 cm each side")),
    "flare-skirt.length": _row("How long is the skirt?", *_SKIRT_LENGTH),
    "flare-skirt.rise": _row("Where does the skirt's top sit?", *_RISE),
    "flare-skirt.suns": _row(
        "How full is the flared skirt?",
        v("slight", 0.25, "slightly flared, A-line"), v("half-circle", 0.5, "a half circle"),
        v("three-quarter", 0.75, "a three-quarter circle"), v("full-circle", 1.0, "a full circle"),
        v("double-circle", 1.9, "very full, nearly a double circle")),
    "flare-skirt.skirt-many-panels.n_panels": _row(
        "How many gores (panels) does the skirt have?", *_counts(4, 6, 8, 12, 15, what="panels")),
    "flare-skirt.skirt-many-panels.panel_curve": _row(
        "How curved is each gore's hem?",
        v("strong-in", -0.35, "strongly curved inward"), v("in", -0.25, "curved inward"),
        v("slight-in", -0.15, "slightly curved inward"), v("straight", 0, "straight"),
        v("slight-out", 0.15, "slightly curved outward"), v("out", 0.25, "curved outward"),
        v("strong-out", 0.35, "strongly curved outward"), v("very-strong-out", 0.45, "very strongly curved outward")),
    "flare-skirt.asymm.front_length": _row(
        "High-low skirt: how much shorter is the front than the back?",
        v("subtle", 0.8, "a little shorter"), v("moderate", 0.5, "about half the back length"),
        v("dramatic", 0.25, "much shorter, a dramatic high-low")),
    "flare-skirt.cut.add": _row(
        "Is there a V-shaped opening cut into the skirt's hem?",
        v("no-cut", False, "no"), v("cut", True, "yes, a V-shaped hem opening")),
    "flare-skirt.cut.depth": _row(
        "How deep is the hem opening?",
        v("shallow", 0.2, "shallow"), v("half", 0.5, "to about half the length"), v("deep", 0.8, "deep")),
    "flare-skirt.cut.width": _row(
        "How wide is the hem opening?",
        v("narrow", 0.07, "narrow"), v("medium", 0.15, "medium"), v("wide", 0.35, "wide")),
    "flare-skirt.cut.place": _row(
        "Where along the hem is the opening?",
        v("back-edge", -0.9, "far round the back"), v("back", -0.5, "at the back"),
        v("front", 0.5, "at the front"), v("front-edge", 0.9, "far round the front")),
    "godet-skirt.base": _row(
        "Which skirt are the godets inserted into?", _SKIRT_BASES["Skirt2"], _SKIRT_BASES["PencilSkirt"]),
    "godet-skirt.insert_w": _row(
        "How wide is each godet at the hem?",
        v("narrow", 12, "narrow, about 12 cm"), v("medium", 20, "medium, about 20 cm"),
        v("wide", 35, "wide, about 35 cm")),
    "godet-skirt.insert_depth": _row(
        "How tall is each godet?",
        v("short", 15, "short, about 15 cm"), v("medium", 25, "medium, about 25 cm"),
        v("tall", 40, "tall, about 40 cm")),
    "godet-skirt.num_inserts": _row(
        "How many godets are there in all?", *_counts(4, 6, 8, 10, 12, what="godets")),
    "godet-skirt.cuts_distance": _row(
        "How far apart are the godets along the hem?",
        v("touching", 0, "touching"), v("close", 3, "close, about 3 cm"), v("apart", 5, "about 5 cm apart"),
        v("spaced", 9, "well spaced, about 9 cm")),
    "pencil-skirt.length": _row("How long is the pencil skirt?", *_NARROW_SKIRT_LENGTH),
    "pencil-skirt.rise": _row("Where does the pencil skirt's top sit?", *_RISE),
    "pencil-skirt.flare": _row(
        "How wide is the pencil skirt's hem compared with the hips?",
        v("hobble", 0.8, "narrower than the hips, a hobble or tulip"), v("straight", 1.0, "straight"),
        v("a-line", 1.25, "an A-line"), v("wide-a-line", 1.45, "a wide A-line")),
    "pencil-skirt.low_angle": _row(
        "Is the hem level or slanted?",
        v("level", 0, "level"), v("slight-slant", 10, "slightly slanted"),
        v("steep-slant", 25, "steeply slanted"), v("reverse-slant", -15, "slanted the other way")),
    "pencil-skirt.front_slit": _row("Is there a slit at the centre front?", *_SLITS),
    "pencil-skirt.back_slit": _row("Is there a slit at the centre back (a kick pleat)?", *_SLITS),
    "pencil-skirt.left_slit": _row("Is there a slit in the left side seam?", *_SLITS),
    "pencil-skirt.right_slit": _row("Is there a slit in the right side seam?", *_SLITS),
    "pencil-skirt.style_side_cut": _row(
        "Is there a decorative cut-out in the skirt's side?",
        v("none", None, "none"), v("sun", "Sun", "a sun-shaped cut-out")),
    "levels-skirt.base": _row(
        "Tiered skirt: what is the top tier?", *_SKIRT_BASES.values()),
    "levels-skirt.level": _row(
        "Tiered skirt: what is each added tier?",
        _SKIRT_BASES["Skirt2"], _SKIRT_BASES["SkirtCircle"], _SKIRT_BASES["AsymmSkirtCircle"]),
    "levels-skirt.num_levels": _row(
        "How many tiers are added below the top tier?", *_counts(1, 2, 3, 4, 5, what="tiers below the top")),
    "levels-skirt.level_ruffle": _row(
        "How gathered is each tier?",
        v("flat", 1.0, "flat"), v("gathered", 1.3, "gathered"), v("full", 1.6, "fully gathered")),
    "levels-skirt.length": _row(
        "How long is the tiered skirt in all?",
        v("mini", 0.25, "a mini"), v("knee", 0.45, "knee length"), v("midi", 0.65, "midi, mid-calf"),
        v("maxi", 0.9, "maxi, to the ankle")),
    "levels-skirt.rise": _row("Where does the tiered skirt's top sit?", *_RISE),
    "levels-skirt.base_length_frac": _row(
        "How long is the top tier, compared with the whole skirt?",
        v("short", 0.3, "a short top tier"), v("even", 0.5, "half the length"), v("long", 0.7, "a long top tier")),
    "pants.length": _row(
        "How long are the pants?",
        v("shorts", 0.2, "shorts"), v("bermuda", 0.4, "bermuda shorts, to the knee"),
        v("capri", 0.65, "capri or cropped, mid-calf"), v("ankle", 0.82, "ankle length"),
        v("full", 0.9, "full length")),
    "pants.width": _row(
        "How wide are the pant legs?",
        v("fitted", 1.0, "fitted, skinny"), v("relaxed", 1.2, "relaxed"), v("wide", 1.45, "wide-leg, palazzo")),
    "pants.flare": _row(
        "How do the legs change towards the hem?",
        v("tapered", 0.7, "tapered, narrower at the ankle"), v("straight", 1.0, "straight"),
        v("bootcut", 1.1, "bootcut"), v("flared", 1.2, "flared, bell-bottoms")),
    "pants.rise": _row("Where does the waist of the pants sit?", *_RISE),
    "pants.cuff.type": _row("Is there a cuff at the end of the legs, and which kind?", *_CUFF_TYPES),
    "pants.cuff.top_ruffle": _row(
        "How much is the leg gathered into its cuff (joggers)?",
        v("flat", 1.0, "not gathered"), v("gathered", 1.4, "gathered"), v("full", 1.8, "fully gathered")),
    "pants.cuff.cuff_len": _row(
        "How long is the leg cuff?",
        cm("narrow", 5, "narrow, about 5 cm"), cm("medium", 8, "medium, about 8 cm"),
        cm("deep", 15, "deep, about 15 cm")),
    "pants.cuff.skirt_fraction": _row("Band-and-frill leg cuff: how much of it is frill?", *_CUFF_SPLIT),
    "pants.cuff.skirt_flare": _row("How flared is the leg cuff's frill?", *_CUFF_FLARE),
    "pants.cuff.skirt_ruffle": _row("How gathered is the top of the leg cuff's frill?", *_GATHER),
}


def _within(param: Param, value: Value) -> bool:
    if param.is_select or param.kind is Kind.BOOL:
        return value in param.allowed
    return isinstance(value, (int, float)) and not isinstance(value, bool) and param.low <= value <= param.high


def _left_row(path: str) -> LabelRow:
    right = _ROWS[path[len(LEFT_PREFIX):]]
    param = BY_PATH[path]
    labels = tuple(s for s in right.labels if s.cm is not None or _within(param, s.value))
    return LabelRow(LEFT_QUESTION + right.question, labels)


def _all_rows() -> Mapping[str, LabelRow]:
    rows = {}
    for param in PARAMS:
        if param.path in _ROWS:
            rows[param.path] = _ROWS[param.path]
        elif param.path.startswith(LEFT_PREFIX):
            rows[param.path] = _left_row(param.path)
    return MappingProxyType(rows)


LABELS: Mapping[str, LabelRow] = _all_rows()
"""The question and labels of every parameter, keyed by path, in the parameter table's order."""


def _length_unit_cm(param: Param, body: Body) -> float:
    """How many cm one unit of the parameter stands for on ``body``."""
    if param.unit == "cm":
        return 1.0
    match = re.fullmatch(r"fraction of body\.(\w+)", param.unit)
    if match is None:
        raise ValueError(f"{param.path} ({param.unit}) cannot take a label in cm")
    return float(body[match.group(1)])


def label_value(param: Param, spec: LabelSpec, body: Body | None = None) -> Value:
    """The value ``spec`` stands for on ``body`` (default: the mean body), inside the range."""
    if spec.cm is None:
        return spec.value
    raw = spec.cm / _length_unit_cm(param, body or default_body())
    clamped = min(max(raw, float(param.low)), float(param.high))
    if param.kind is Kind.INT:
        return int(round(clamped))
    return min(max(round(clamped, DECIMALS), float(param.low)), float(param.high))
