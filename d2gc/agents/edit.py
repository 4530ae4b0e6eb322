"""Edit instructions: "make the sleeves longer and add a hood" changes only what it names.

An instruction is split into clauses (``and``, commas, ``then``). In each clause:

* *actions* add or remove a piece ("add a hood", "sleeveless", "remove the cuffs", "a V-neck");
* a *part* ("sleeves", "skirt", "neckline") with a *change* ("longer", "wider", "deeper")
  moves that part's parameter one label along (the next label above or below its value);
* a part with a *label* of its own ("knee-length skirt", "three-quarter sleeves") sets it.

A part resolves to the parameter the design's garment reads (``skirt`` is the pencil skirt's
length in a pencil skirt, the circle skirt's in a circle skirt). Nothing else changes. With a
model, the parameters the instruction names are asked about (pictures too) and its labels
replace the lexicon's; the model can change no other parameter. An instruction that names
nothing changes nothing (``agent-edit-nothing-named``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Mapping, Sequence

from d2gc.agents.backends.base import Backend, Image
from d2gc.agents.flow import Brief, Session, ask_questions
from d2gc.agents.repair_loop import design_document, own_sections
from d2gc.agents.transcript import Transcript
from d2gc.agents.vocabulary import ParamVocabulary, is_active, vocabulary
from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.inputs.design import Design
from d2gc.inputs.labels import UNSURE
from d2gc.inputs.params import BY_PATH, Value
from d2gc.inputs.value_checks import spelled

_BOTTOM_LENGTHS = ("pencil-skirt.length", "flare-skirt.length", "skirt.length", "levels-skirt.length", "pants.length")

#: part -> (words that name it, {aspect: the parameters it may be, first read one wins})
PARTS: dict[str, tuple[str, dict[str, tuple[str, ...]]]] = {
    "sleeve": (r"sleeves?", {"length": ("sleeve.length",), "width": ("sleeve.end_width",),
                             "fullness": ("sleeve.connect_ruffle",)}),
    "cuff": (r"cuffs?", {"length": ("sleeve.cuff.cuff_len", "pants.cuff.cuff_len")}),
    "hood": (r"hood", {"length": ("collar.component.hood_length",), "depth": ("collar.component.hood_depth",),
                       "width": ("collar.component.hood_depth",)}),
    "collar": (r"collar|turtleneck|lapel", {"length": ("collar.component.depth",),
                                            "width": ("collar.component.depth",)}),
    "back": (r"back neck(?:line)?|back", {"depth": ("collar.bc_depth",)}),
    "neckline": (r"neck(?:line)?|neck opening", {"depth": ("collar.fc_depth",), "width": ("collar.width",)}),
    "armhole": (r"armholes?", {"depth": ("sleeve.connecting_width",)}),
    "waistband": (r"waist ?band|band", {"width": ("waistband.width",), "fit": ("waistband.waist",)}),
    "skirt": (r"skirt|hem", {"length": ("pencil-skirt.length", "flare-skirt.length", "skirt.length",
                                        "levels-skirt.length"),
                             "fullness": ("flare-skirt.suns", "skirt.ruffle", "pencil-skirt.flare",
                                          "levels-skirt.level_ruffle")}),
    "pants": (r"pants|trousers|jeans|shorts|legs?", {"length": ("pants.length",), "width": ("pants.width",),
                                                     "fullness": ("pants.flare",), "rise": ("pants.rise",)}),
    "top": (r"top|shirt|blouse|tunic|tee|t-shirt|bodice|sweater|hoodie",
            {"length": ("shirt.length",), "width": ("shirt.width",), "fullness": ("shirt.flare",)}),
    "dress": (r"dress|garment|it", {"length": _BOTTOM_LENGTHS + ("shirt.length",)}),
}

#: change words -> (aspect, direction); the first that matches a clause wins
CHANGES: tuple[tuple[str, str, int], ...] = (
    (r"more flared|flare (?:it )?more|fuller|puffier|more gathered", "fullness", +1),
    (r"less flared|straighter|less full|less gathered", "fullness", -1),
    (r"longer|lengthen|taller|extend", "length", +1),
    (r"shorter|shorten|crop(?:ped)?", "length", -1),
    (r"deeper|lower|plunging", "depth", +1),
    (r"shallower|higher", "depth", -1),
    (r"wider|looser|roomier|baggier|bigger", "width", +1),
    (r"narrower|tighter|slimmer|more fitted|skinnier|smaller", "width", -1),
)
# a part's aspect a change may fall back to when the part has not that aspect ("a wider skirt")
ASPECT_FALLBACK = {"width": ("fullness", "fit"), "fullness": ("width",), "depth": ("length",), "length": ("depth",)}

#: actions: words -> the values they set
ACTIONS: tuple[tuple[str, dict[str, Value]], ...] = (
    (r"(?:remove|no|without|take off|drop) (?:the |a |its )?(?:hood|collar|lapel|turtleneck)",
     {"collar.component.style": None}),
    (r"(?:remove|no|without|take off|drop|cut off) (?:the |its )?sleeves|sleeveless", {"sleeve.sleeveless": True}),
    (r"(?:add|with|give it|put) (?:some |long |short )?sleeves", {"sleeve.sleeveless": False}),
    (r"(?:remove|no|without|drop) (?:the |its )?cuffs?", {"sleeve.cuff.type": None, "pants.cuff.type": None}),
    (r"(?:remove|no|without|drop) (?:the |its )?waist ?band", {"meta.wb": None}),
    (r"(?:add|with|give it|put)(?: on)? (?:a |an )?(?:\w+ )?hood|hooded", {"collar.component.style": "Hood2Panels"}),
    (r"turtle ?neck|mock neck", {"collar.component.style": "Turtle"}),
    (r"(?:add|with|give it) (?:a |an )?lapels?|lapel collar", {"collar.component.style": "SimpleLapel"}),
    (r"(?:add|with|give it) (?:a |an )?(?:straight )?waist ?band", {"meta.wb": "StraightWB"}),
    (r"strapless", {"shirt.strapless": True}),
    (r"asymmetric|one[- ]shoulder", {"left.enable_asym": True}),
    (r"symmetric", {"left.enable_asym": False}),
    (r"v[- ]neck(?:line)?", {"collar.f_collar": "VNeckHalf"}),
    (r"square neck(?:line)?", {"collar.f_collar": "SquareNeckHalf"}),
    (r"(?:round|crew|scoop) neck(?:line)?", {"collar.f_collar": "CircleNeckHalf"}),
    (r"(?:add|with|give it) (?:a |an )?(?:front )?slit", {"pencil-skirt.front_slit": 0.4, "skirt.bottom_cut": 0.2}),
    (r"(?:add|with|give it) (?:a |an )?back slit|kick pleat", {"pencil-skirt.back_slit": 0.4}),
    (r"(?:add|with|give it) (?:a |an )?side slit", {"pencil-skirt.left_slit": 0.4, "skirt.bottom_cut": 0.2}),
    (r"(?:add|with|give it) (?:a |an )?(?:\w+ )?cuffs?", {"sleeve.cuff.type": "CuffBand", "pants.cuff.type": "CuffBand"}),
)


@dataclass(frozen=True)
class Change:
    path: str
    before: Value
    after: Value
    label: str | None  # the label the new value is, where it is one

    def line(self) -> str:
        named = f" ({self.label})" if self.label else ""
        return f"{self.path}: {spelled(self.before)} -> {spelled(self.after)}{named}"


@dataclass
class EditResult:
    """The design before and after, the changes (only parameters the instruction named), and
    notes on what could not be done."""

    before: Design
    after: Design
    changes: list[Change]
    notes: list[str] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    transcript: Transcript = field(default_factory=Transcript)

    def diff(self) -> str:
        return "\n".join(c.line() for c in self.changes)

    def document(self) -> dict:
        """The edited design document: the values the original gave and those the edit changed,
        then the original's own ``body:`` and ``allowance:`` sections, unchanged: an edit is of the
        garment, not of the body it is drafted for or of how it is cut."""
        keep = sorted(self.before.given | {c.path for c in self.changes})
        sections = own_sections(self.before.body, self.before.allowance)
        return {**design_document(self.after.values, keep=keep), **sections}


def clauses(instruction: str) -> list[str]:
    text = " ".join(instruction.lower().split())
    text = re.sub(r"(\w)-(length|long|sleeved)\b", r"\1 \2", text)  # "knee-length" names the label "knee"
    return [c.strip() for c in re.split(r",|;|\band\b|\bthen\b|\balso\b|\bplus\b", text) if c.strip()]


def _has(pattern: str, text: str) -> bool:
    return re.search(rf"(?<![\w-])(?:{pattern})(?![\w-])", text) is not None


def _actions(clause: str, design: Design) -> dict[str, Value]:
    """The action values of a clause, for the parameters the garment reads (or switches)."""
    for pattern, values in ACTIONS:
        if _has(pattern, clause):
            readable = {p: v for p, v in values.items() if is_active(design, p)}
            return readable or dict(list(values.items())[:1])
    return {}


def _parts(clause: str) -> list[str]:
    return [name for name, (pattern, _) in PARTS.items() if _has(pattern, clause)]


def _param_for(part: str, aspect: str, design: Design) -> str | None:
    aspects = PARTS[part][1]
    for candidate in (aspect, *ASPECT_FALLBACK.get(aspect, ())):
        for path in aspects.get(candidate, ()):
            if is_active(design, path):
                return path
    return None


def _step(path: str, value: Value, direction: int, vocab: Mapping[str, ParamVocabulary]) -> tuple[Value, str] | None:
    """The next label above (``+1``) or below (``-1``) the value, or None at the end."""
    labels = sorted((label for label in vocab[path].labels if isinstance(label.value, (int, float))
                     and not isinstance(label.value, bool)), key=lambda label: label.value)
    current = float(value)
    if direction > 0:
        ahead = [label for label in labels if label.value > current + 1e-9]
        return (ahead[0].value, ahead[0].name) if ahead else None
    behind = [label for label in labels if label.value < current - 1e-9]
    return (behind[-1].value, behind[-1].name) if behind else None


def _label_words(name: str) -> str:
    return name.replace("-", "[- ]")


def _named_label(clause: str, part: str, design: Design, vocab) -> tuple[str, str] | None:
    """A label of one of the part's read parameters written in the clause ("knee", "three-quarter")."""
    for aspect in PARTS[part][1]:
        path = _param_for(part, aspect, design)
        if path is None or path in ("collar.component.style",):
            continue
        for label in vocab[path].labels:
            if label.name not in ("none", "regular", "straight") and _has(_label_words(label.name), clause):
                return path, label.name
    return None


def lexicon_changes(instruction: str, design: Design, vocab: Mapping[str, ParamVocabulary]
                    ) -> tuple[dict[str, Value], list[str]]:
    """What the instruction's words change, by the lexicon (see the module), and notes."""
    changes: dict[str, Value] = {}
    notes: list[str] = []
    parts_of = [(clause, _parts(clause)) for clause in clauses(instruction)]
    for clause, _ in parts_of:  # actions first: "add sleeves and make them long" reads the sleeves
        changes.update(_actions(clause, design.with_values(changes)))
    current = design.with_values(changes)
    for clause, parts in parts_of:
        change = next(((aspect, sign) for pattern, aspect, sign in CHANGES if _has(pattern, clause)), None)
        for part in parts or (["dress"] if change else []):
            named = _named_label(clause, part, current, vocab)
            if named is not None:
                changes[named[0]] = vocab[named[0]].label(named[1]).value
                continue
            if change is None:
                continue
            path = _param_for(part, change[0], current)
            if path is None:
                notes.append(f"'{clause}': this garment has no {part} {change[0]} to change")
                continue
            stepped = _step(path, current[path], change[1], vocab)
            if stepped is None:
                notes.append(f"'{clause}': {path} is already at its {'last' if change[1] > 0 else 'first'} label")
                continue
            changes[path] = stepped[0]
            current = current.with_values({path: stepped[0]})
            break  # a change applies to the first part of the clause that has it
    return changes, notes


def edit_design(design: Design, instruction: str, *, images: Sequence[Image] = (), backend: Backend | None = None,
                body=None, seed: int | None = None) -> EditResult:
    """Apply ``instruction`` to ``design`` (see the module), its labels in cm measured on the body
    the design is compiled on: its own ``body:`` section (:attr:`Design.body`), else ``body``,
    else the mean body (the order of :func:`d2gc.inputs.documents.resolve_body`)."""
    vocab = vocabulary(design.body if design.body is not None else body)
    changes, notes = lexicon_changes(instruction, design, vocab)
    transcript = Transcript()
    diagnostics: list[Diagnostic] = []
    if backend is not None:
        changes = _model_changes(backend, design, instruction, images, changes, vocab, seed, transcript, diagnostics)
    elif images:
        notes.append("the pictures are read only with a model (--backend)")
    after = design.with_values(changes)
    result = EditResult(design, after, _changes(design, after, changes, vocab), notes, diagnostics, transcript)
    if not result.changes:
        result.diagnostics.append(make("agent-edit-nothing-named", f"the instruction {instruction!r} changes nothing "
                                       "in this design", Location(), instruction=instruction, notes=notes))
    return result


def _model_changes(backend, design, instruction, images, changes, vocab, seed, transcript, diagnostics):
    """The model's labels for the parameters the instruction names (the lexicon's finds, and
    the read parameters of the parts it names)."""
    candidates = list(dict.fromkeys([*changes, *_named_part_params(instruction, design.with_values(changes))]))
    if not candidates:
        return changes
    session = Session(backend, transcript, seed)
    current = design.with_values(changes)
    context = ("Edit instruction: " + " ".join(instruction.split()) + "\nThe design's current options:\n" +
               "\n".join(f"- {p}: {spelled(current[p])}" for p in candidates) +
               f"\nGive each parameter its option after the edit; answer \"{UNSURE}\" to leave it as it is.")
    asked = ask_questions(session, Brief(instruction, tuple(images)), candidates, vocab, "edit", context)
    diagnostics.extend(session.diagnostics)
    return {**changes, **{p: vocab[p].label(label).value for p, label in asked.valid.items() if label != UNSURE}}


def _named_part_params(instruction: str, design: Design) -> list[str]:
    found = []
    for clause in clauses(instruction):
        for part in _parts(clause):
            found += [p for paths in PARTS[part][1].values() for p in paths if is_active(design, p)]
    return found


def _changes(before: Design, after: Design, changed: Mapping[str, Value], vocab) -> list[Change]:
    out = []
    for path in (p for p in BY_PATH if p in changed):
        if before[path] == after[path] and type(before[path]) is type(after[path]):
            continue
        label = next((label.name for label in vocab[path].labels
                      if label.value == after[path] and type(label.value) is type(after[path])), None)
        out.append(Change(path, before[path], after[path], label))
    return out
