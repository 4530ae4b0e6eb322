"""The comparison loop (``--refine N``): look at the garment made, compare it with the brief, edit.

Each round renders the current design -- compiled, draped on the body at a coarse resolution
on the CPU and pictured front and back (:mod:`d2gc.sim.pictures`), or, without the drape's
extra, its flat pattern pieces -- and shows the model the brief, the pictures (to backends that
take images) and the design as labels. The model answers under a strict schema: how well the
garment matches the brief (``match``, 0 to 10) and at most :data:`MAX_EDITS` edits, each a
``{param, label}`` whose label is one of that parameter's vocabulary labels. The edits are
applied (only to parameters the garment reads, never its switches: the garment stays the kind
of garment the questions settled), and the next round judges the result.

The score of a design (:class:`Candidate`): first whether it compiles without errors, then the
model's ``match`` of it, then whether its drape succeeded (a coarse drape for a picture fails
more often than a fine one, so it only breaks ties); the best-so-far is the design with the
highest score, the earliest of equal ones.
The loop stops after ``rounds`` edits, when the edits change nothing, or when an edited design
does not compile; the last edited design is judged once more (one request without edits taken).
"""

from __future__ import annotations

import io
import tempfile
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from d2gc.agents.backends.base import Backend, BackendError, Image, Message, Request
from d2gc.agents.flow import Brief, parse_reply
from d2gc.agents.questions import question_lines
from d2gc.agents.transcript import Transcript
from d2gc.agents.vocabulary import ParamVocabulary, active_parameters, switches, vocabulary
from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.inputs.design import Design

MAX_EDITS = 6
MATCH_MAX = 10
#: the drape of a picture: coarse and bounded, a look rather than a verdict
PICTURE_RESOLUTION_CM = 4.0
PICTURE_FRAMES = 600

SYSTEM_PROMPT = f"""You are the design-checking assistant of a sewing-pattern compiler.
You compare the garment the compiler made with the designer's description (and the designer's
pictures, if any). The garment is shown by its parameters and, when pictures are attached after
the designer's, by pictures of it: draped on a body, front then back, or its flat pattern pieces.
Reply with one JSON object: "match", how well the garment matches the description, from 0 (not at
all) to {MATCH_MAX} (exactly); and "edits", at most {MAX_EDITS} changes that make it match better,
each {{"param": a parameter id listed, "label": one of that parameter's option names}}.
Propose no edits when it matches."""


@dataclass(frozen=True)
class Rendering:
    """What the model is shown of a design: its pictures, a line on how they were made, whether
    it compiled without errors, and whether its drape succeeded (None: not draped)."""

    images: tuple[Image, ...]
    how: str
    compiles: bool
    drape_success: bool | None = None
    errors: tuple[str, ...] = ()


#: design -> its rendering
Render = Callable[[Design], Rendering]


@dataclass(frozen=True)
class Candidate:
    """A design the loop judged: whether it compiles, the model's match, the drape's verdict."""

    design: Design
    compiles: bool
    match: int | None  # None: the model gave no usable judgement
    drape_success: bool | None = None  # None: not draped

    @property
    def score(self) -> tuple[int, int, int]:
        return (int(self.compiles), self.match if self.match is not None else -1, int(self.drape_success is not False))


@dataclass(frozen=True)
class RefineRound:
    candidate: Candidate
    edits: Mapping[str, str]  # param -> label, as applied
    how: str


@dataclass(frozen=True)
class RefineResult:
    """The best design, every round, why the loop stopped, the loop's diagnostics, and the best
    design compiled (a :class:`d2gc.Result`, on the loop's body)."""

    best: Candidate
    rounds: tuple[RefineRound, ...]
    stopped: str
    diagnostics: tuple[Diagnostic, ...]
    compiled: Any = None

    @property
    def design(self) -> Design:
        return self.best.design


def refine(design: Design, backend: Backend, *, rounds: int, body=None, seed: int | None = 0,
           transcript: Transcript | None = None, brief: Brief | None = None,
           render: Render | None = None) -> RefineResult:
    """At most ``rounds`` rounds of render, compare and edit (see the module). ``body``: the
    measurements (a :class:`d2gc.inputs.body.Body`) the labels are read on and the design is
    compiled on; ``brief``: the designer's words and pictures compared with (without one, the
    model judges the garment on its own); ``render``: how a design is shown (default
    :func:`default_render`: drape pictures, else the flat pattern)."""
    import d2gc

    loop = _Loop(backend, transcript if transcript is not None else Transcript(), seed, vocabulary(body),
                 brief or Brief(""), render or default_render(body))
    result = loop.run(design, rounds)
    return replace(result, compiled=d2gc.compile(result.design.to_plain(), body=body))


@dataclass
class _Loop:
    backend: Backend
    transcript: Transcript
    seed: int | None
    vocab: Mapping[str, ParamVocabulary]
    brief: Brief
    render: Render
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def run(self, design: Design, rounds: int) -> RefineResult:
        done: list[RefineRound] = []
        best: Candidate | None = None
        stopped = f"{rounds} round(s) done"
        for number in range(rounds + 1):
            rendering = self.render(design)
            match, edits = self.judge(design, rendering, number)
            candidate = Candidate(design, rendering.compiles, match, rendering.drape_success)
            best = candidate if best is None or candidate.score > best.score else best
            last = number == rounds
            changes = {} if last else self.applicable(design, edits)
            done.append(RefineRound(candidate, changes, rendering.how))
            self.transcript.event("refine", round=number, match=match, compiles=rendering.compiles,
                                  drape_success=rendering.drape_success,
                                  errors=list(rendering.errors), edits=dict(changes))
            if last:
                break
            if not rendering.compiles and number > 0:
                stopped = "an edited design did not compile"
                break
            if not changes:
                stopped = "the edits changed nothing"
                break
            design = design.with_values({p: self.vocab[p].label(label).value for p, label in changes.items()})
        return RefineResult(best, tuple(done), stopped, tuple(self.diagnostics))

    def judge(self, design: Design, rendering: Rendering, number: int) -> tuple[int | None, list]:
        """The model's match and edits for the design as rendered."""
        editable = editable_parameters(design)
        request = Request(tuple(self.messages(design, rendering, editable)), edit_schema(editable, self.vocab),
                          "refine", seed=self.seed, max_tokens=32 + 24 * MAX_EDITS, temperature=0.0,
                          description=self.brief.words)
        try:
            reply = self.backend.complete(request)
        except BackendError as error:
            self.transcript.exchange(f"refine{number}", request, error=error)
            raise
        self.transcript.exchange(f"refine{number}", request, reply)
        value = parse_reply(reply)
        if not isinstance(value, Mapping):
            self.diagnostics.append(make("agent-reply-not-json", f"refine round {number}: the reply is not a JSON "
                                         "object", Location(), step=f"refine{number}", reply=reply.text[:200]))
            return None, []
        match = value.get("match")
        valid_match = isinstance(match, int) and not isinstance(match, bool) and 0 <= match <= MATCH_MAX
        edits = value.get("edits")
        return (match if valid_match else None), (list(edits) if isinstance(edits, list) else [])

    def messages(self, design: Design, rendering: Rendering, editable: Sequence[str]) -> list[Message]:
        words = self.brief.words or "(no description: judge the garment as a garment)"
        current = "\n".join(f"- {p}: {self.label_of(design, p)}" for p in editable)
        options = "\n".join(line for p in editable for line in question_lines(p, self.vocab)[:-1])
        text = (f"Garment description:\n{words}\n\nThe garment made ({rendering.how}), parameter by parameter:\n"
                f"{current}\n\nParameters you may change, with their options:\n{options}")
        # the designer's pictures first, then the garment's, to a backend that takes images
        images = self.brief.images + rendering.images if getattr(self.backend, "accepts_images", False) else ()
        return [Message("system", SYSTEM_PROMPT), Message("user", text, images)]

    def label_of(self, design: Design, path: str) -> str:
        return _nearest(self.vocab[path], design[path])

    def applicable(self, design: Design, edits: Sequence[Any]) -> dict[str, str]:
        """The edits that name an editable parameter and one of its labels and change its value;
        the others are reported and dropped."""
        editable = set(editable_parameters(design))
        out: dict[str, str] = {}
        for edit in edits[:MAX_EDITS]:
            param = edit.get("param") if isinstance(edit, Mapping) else None
            label = edit.get("label") if isinstance(edit, Mapping) else None
            if param not in editable or label not in self.vocab[param].names:
                self.diagnostics.append(make("agent-answer-invalid", f"refine: {edit!r} is not a parameter this "
                                             "garment reads with one of its labels", Location(),
                                             params=[param] if param in self.vocab else [], problem="edit"))
                continue
            if self.vocab[param].label(label).value != design[param]:
                out[param] = label
        return out


def _nearest(entry: ParamVocabulary, value: Any) -> str:
    exact = [label.name for label in entry.labels if label.value == value and type(label.value) is type(value)]
    if exact:
        return exact[0]
    numbers = [label for label in entry.labels if isinstance(label.value, (int, float))
               and not isinstance(label.value, bool)]
    if numbers and isinstance(value, (int, float)) and not isinstance(value, bool):
        return min(numbers, key=lambda label: abs(float(label.value) - float(value))).name
    return str(value)


def editable_parameters(design: Design) -> tuple[str, ...]:
    """The parameters the garment reads, less the switches that decide which garment it is."""
    fixed = set(switches())
    return tuple(p for p in active_parameters(design) if p not in fixed)


def edit_schema(paths: Sequence[str], vocab: Mapping[str, ParamVocabulary]) -> dict:
    """``{"match": 0..10, "edits": [{param, label}, ...]}``, each edit's label one of its
    parameter's labels (one alternative per parameter), strict: every property required."""
    alternatives = [{"type": "object",
                     "properties": {"param": {"type": "string", "enum": [p]},
                                    "label": {"type": "string", "enum": list(vocab[p].names)}},
                     "required": ["param", "label"], "additionalProperties": False} for p in paths]
    edits: dict[str, Any] = {"type": "array", "maxItems": MAX_EDITS}
    edits["items"] = {"anyOf": alternatives} if alternatives else {"type": "object", "properties": {},
                                                                   "required": [], "additionalProperties": False}
    if not alternatives:
        edits["maxItems"] = 0
    return {"type": "object",
            "properties": {"match": {"type": "integer", "minimum": 0, "maximum": MATCH_MAX}, "edits": edits},
            "required": ["match", "edits"], "additionalProperties": False}


# --- rendering ---------------------------------------------------------------------------

def default_render(body=None, body_mesh=None) -> Render:
    """Compile on ``body``; drape on ``body_mesh`` (default: the mean body's mesh, when ``body``
    is the mean body or None) and picture front and back; without the drape's extra, no
    OpenGL, or no mesh for the body, the flat pattern pieces."""
    import d2gc

    def render(design: Design) -> Rendering:
        result = d2gc.compile(design.to_plain(), body=body)
        if result.pattern is None or not result.ok:
            return Rendering((), "it does not compile", False, errors=tuple(d.code for d in result.errors))
        draped = drape_pictures(result, body, body_mesh)
        if draped is not None:
            return draped
        picture = flat_picture(result.pattern.ir)
        return Rendering((picture,) if picture else (), "its flat pattern pieces" if picture else "no picture", True)

    return render


def drape_pictures(result, body=None, body_mesh=None) -> Rendering | None:
    """Front and back PNGs of a coarse CPU drape, or None where it cannot be made here."""
    try:
        from d2gc.sim.pictures import RenderError
    except ImportError:
        return None
    try:
        import d2gc
        from d2gc.sim.pictures import GARMENT_RGB, render_views

        mesh = body_mesh if body_mesh is not None else _mean_mesh(body)
        if mesh is None:
            return None
        draped = d2gc.drape(result, mesh, resolution_cm=PICTURE_RESOLUTION_CM, frames=PICTURE_FRAMES)
        if draped.garment is None or draped.run is None:
            return None
        import numpy as np

        tris = draped.garment.triangles()
        colours = np.tile(np.asarray(GARMENT_RGB), (len(tris), 1))
        with tempfile.TemporaryDirectory() as folder:
            paths = {view: Path(folder) / f"{view}.png" for view in ("front", "back")}
            render_views(mesh.vertices, mesh.triangles, draped.run.positions, tris, colours, paths)
            images = tuple(Image(paths[view].read_bytes(), "image/png") for view in ("front", "back"))
    except (ImportError, RenderError):
        return None
    verdict = "the drape succeeded" if draped.success else f"the drape failed: {draped.reason}"
    return Rendering(images, f"draped on the body, front and back; {verdict}", True, draped.success)


def _mean_mesh(body):
    from d2gc.inputs.body import MEAN_ALL
    from d2gc.sim import read_body_mesh
    from d2gc.sim.bodymesh import default_body_path

    if body is not None and dict(body.measurements) != dict(MEAN_ALL):
        return None  # a mesh of another body needs anny (the fit extra): the flat pieces instead
    return read_body_mesh(default_body_path())


#: pixels per cm of the flat picture, and the gap between pieces (cm)
FLAT_SCALE, FLAT_GAP_CM = 4, 4.0


def flat_picture(pattern) -> Image | None:
    """The pattern's pieces side by side, outlined and filled, as a PNG (None without Pillow)."""
    try:
        from PIL import Image as PILImage, ImageDraw
    except ImportError:
        return None
    from d2gc.pattern.shapes import edge_points

    outlines = [[pt for edge in panel.edges for pt in edge_points(panel, edge, 16)] for panel in pattern.panels]
    boxes = [(min(x for x, _ in o), min(y for _, y in o), max(x for x, _ in o), max(y for _, y in o))
             for o in outlines if o]
    width = sum(b[2] - b[0] for b in boxes) + FLAT_GAP_CM * (len(boxes) + 1)
    height = max((b[3] - b[1] for b in boxes), default=1.0) + 2 * FLAT_GAP_CM
    picture = PILImage.new("RGB", (max(1, int(width * FLAT_SCALE)), max(1, int(height * FLAT_SCALE))), "white")
    draw = ImageDraw.Draw(picture)
    left = FLAT_GAP_CM
    for outline, (x0, y0, x1, y1) in zip((o for o in outlines if o), boxes):
        # the picture's y runs down, the pattern's up
        points = [((left + x - x0) * FLAT_SCALE, (FLAT_GAP_CM + y1 - y) * FLAT_SCALE) for x, y in outline]
        draw.polygon(points, fill=(184, 200, 228), outline=(40, 60, 110))
        left += x1 - x0 + FLAT_GAP_CM
    out = io.BytesIO()
    picture.save(out, format="PNG", optimize=False)
    return Image(out.getvalue(), "image/png")
