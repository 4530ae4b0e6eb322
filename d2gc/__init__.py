"""d2gc: design concepts to sewing patterns through checked garment programs.

The Python API (docs/api.md): ``compile``, ``read_design``, ``read_body`` and ``drape``. Bad
input never raises: it comes back as diagnostics (``Diagnostic.to_dict()`` gives plain data).
Importing ``d2gc`` loads nothing else; each call imports what it needs.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable, Mapping, Union

__version__ = "0.1.0"

if TYPE_CHECKING:
    from d2gc.diagnostics import Diagnostic
    from d2gc.inputs.body import Body
    from d2gc.inputs.design import Design
    from d2gc.pattern.ir import Pattern as PatternIR

#: a document: a path (``Path``, or a ``str`` naming a .yaml/.yml/.json file), YAML or JSON
#: text, or the parsed data (a mapping)
Source = Union[str, Path, Mapping[str, Any]]

__all__ = ["Pattern", "Result", "Source", "compile", "drape", "read_body", "read_design"]

_DOCUMENT_SUFFIXES = (".yaml", ".yml", ".json")


@dataclass(frozen=True)
class Pattern:
    """A compiled sewing pattern: ``ir`` is the frozen pattern IR (:mod:`d2gc.pattern.ir`); the
    ``to_*`` methods give the bytes ``d2gc compile`` writes for each format."""

    ir: "PatternIR"
    errors: tuple[str, ...] = ()  # the error codes of a pattern built with errors; its JSON says so
    #: the design's ``allowance:`` section (:class:`d2gc.inputs.allowance_section.Allowance`): the print
    #: outputs' allowances where a ``to_*`` call gives none
    allowance: Any = field(default=None, compare=False)

    @property
    def name(self) -> str:
        return self.ir.name

    def to_json(self) -> bytes:
        """GarmentCode specification JSON (UTF-8); an invalid pattern carries
        ``"d2gc": {"valid": false, "errors": [...]}``, as ``d2gc compile --allow-invalid`` writes it."""
        marker = {"valid": False, "errors": list(self.errors)} if self.errors else None
        return self._emit("json", marker=marker)

    def to_svg(self, *, markings: bool = False, seam_allowance: float | None = None,
               hem_allowance: float | None = None) -> bytes:
        """The flat drawing at 1:1 scale (cm), with stitch marks (UTF-8 SVG); with ``markings`` (or an
        allowance given) the drawing ready to cut (docs/print.md). An invalid pattern is marked so."""
        marked = markings or seam_allowance is not None or hem_allowance is not None
        allowances = self._allowances(seam_allowance, hem_allowance) if marked else {}
        return self._emit("svg", markings=marked or None, invalid=self.errors or None, **allowances)

    def to_dxf(self) -> bytes:
        """DXF R2010 in cm, one layer and block per panel."""
        return self._emit("dxf")

    def to_pdf(self, *, paper: str = "a4", seam_allowance: float | None = None,
               hem_allowance: float | None = None) -> bytes:
        """The printable PDF ready to cut (docs/print.md): cover with a 10 cm test square, legend
        and cut list, assembly map, and the pattern tiled on ``paper`` (a4, letter, a0, roll91).
        Allowances in cm (defaults 1 and 3; ValueError outside 0..10). Needs the print extra
        (``pip install "d2gc[print]"``): ImportError saying so otherwise."""
        from d2gc.pattern.emit import EMITTERS

        if EMITTERS["pdf"].missing():
            raise ImportError('Pattern.to_pdf needs d2gc\'s print extra (pip install "d2gc[print]"): reportlab')
        return self._emit("pdf", paper=paper, **self._print(seam_allowance, hem_allowance))

    def to_aama(self, *, seam_allowance: float | None = None, hem_allowance: float | None = None) -> bytes:
        """DXF-AAMA / ASTM D6673 (R12, mm): one block per piece, cutting line, sew line, notches,
        grainline and piece text on the standard's layers (docs/print.md)."""
        return self._emit("aama", **self._print(seam_allowance, hem_allowance))

    def cut_list(self, *, seam_allowance: float | None = None, hem_allowance: float | None = None) -> dict:
        """The cut list and the seams' matching record as plain data (the ``cutlist`` format's JSON)."""
        return json.loads(self._emit("cutlist", **self._print(seam_allowance, hem_allowance)))

    def _print(self, seam_allowance, hem_allowance) -> dict:
        return {**self._allowances(seam_allowance, hem_allowance), "invalid": self.errors or None}

    def _allowances(self, seam_allowance, hem_allowance) -> dict:
        """The allowances given, else the design's own (its ``allowance:`` section, docs/print.md)."""
        own = self.allowance
        out = {"seam_allowance": seam_allowance if seam_allowance is not None else getattr(own, "seam", None),
               "hem_allowance": hem_allowance if hem_allowance is not None else getattr(own, "hem", None)}
        if own is not None and own.edges:
            from d2gc.pattern.emit.printing import resolve_edge_allowances

            out["edge_allowances"] = resolve_edge_allowances(self.ir, [(e.panel, e.edge, e.cm) for e in own.edges])[0]
        return out

    def _emit(self, fmt: str, **options: Any) -> bytes:
        from d2gc.pattern.emit import EMITTERS

        return EMITTERS[fmt].emit(self.ir, **{k: v for k, v in options.items() if v is not None}).data


@dataclass(frozen=True)
class Result:
    """What :func:`compile` gives: the pattern (None when it could not be built) and every
    diagnostic (warnings and infos included), sorted."""

    pattern: Pattern | None
    diagnostics: list["Diagnostic"] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """A pattern, and no error."""
        return self.pattern is not None and not any(d.is_error for d in self.diagnostics)

    @property
    def errors(self) -> list["Diagnostic"]:
        return [d for d in self.diagnostics if d.is_error]

    def to_dict(self) -> dict:
        """Plain data: ``ok``, the pattern's name, and the diagnostics as dicts."""
        return {"ok": self.ok, "pattern": self.pattern.name if self.pattern else None,
                "diagnostics": [d.to_dict() for d in self.diagnostics]}


def _checked(source: Source, given_body: "Body | None" = None):
    """The checked document (:class:`d2gc.inputs.documents.Checked`) of a path, a text or a mapping."""
    from d2gc.inputs import documents

    if isinstance(source, Path) or (isinstance(source, str) and _names_a_file(source)):
        return documents.check_path(str(source), given_body, beside=True)
    if isinstance(source, Mapping):
        text = json.dumps(source, indent=1, ensure_ascii=False, default=str)
        return documents.check_text(text, None, given_body)
    if isinstance(source, str):
        return documents.check_text(source, None, given_body)
    raise TypeError(f"a design or body is a path, YAML/JSON text or a mapping, not {type(source).__name__}")


def _is_design(source) -> bool:
    from d2gc.inputs.design import Design

    return isinstance(source, Design)


def _design_checked(design: "Design", body: "Body | None"):
    """A design already read (:func:`read_design`) as a checked document, compiled on the body
    ``d2gc compile`` gives its file: the document's own ``body:`` section, else ``body``, else a
    ``body.yaml`` beside the file it was read from, else the mean body; the design rules run
    again on that body. Its document's ``allowance:`` section is the printed pattern's, as on
    the command line."""
    from d2gc.inputs.documents import Checked, resolve_body
    from d2gc.pipeline import design_rules

    compile_body, found = resolve_body(design.source_path, design.body, body, beside=True)
    if compile_body is None:  # the body.yaml beside its file has errors: they say so
        return Checked(design.source_path, "design", tuple(found))
    return Checked(design.source_path, "design", tuple(found) + tuple(design_rules(design, compile_body)),
                   design=design, compile_body=compile_body, allowance=design.allowance)


def _names_a_file(text: str) -> bool:
    return "\n" not in text and text.strip().lower().endswith(_DOCUMENT_SUFFIXES)


def read_design(source: Source) -> tuple["Design | None", list["Diagnostic"]]:
    """(the design, its diagnostics): the document's values checked against the parameter table,
    and the design rules on the design's body (its own ``body:`` section, a ``body.yaml`` beside
    a design file, else the mean body). The design is None when the document is not a design
    or cannot be read; the diagnostics say why."""
    checked = _checked(source)
    if checked.kind not in (None, "design"):
        return None, list(checked.diagnostics) + [_not_a("design", checked)]
    if checked.design is None:
        return None, list(checked.diagnostics)
    # what compile needs to give the design the body and the allowances `d2gc compile FILE` gives it
    return replace(checked.design, body=checked.body, source_path=checked.path, allowance=checked.allowance), \
        list(checked.diagnostics)


def read_body(source: Source) -> tuple["Body | None", list["Diagnostic"]]:
    """(the body, its diagnostics): a body document's measurements, the missing ones estimated
    (each estimate is an info). None when it is not a body or cannot be read."""
    checked = _checked(source)
    if checked.kind not in (None, "body"):
        return None, list(checked.diagnostics) + [_not_a("body", checked)]
    return checked.body, list(checked.diagnostics)


def _not_a(kind: str, checked) -> "Diagnostic":
    from d2gc.diagnostics import Location, make

    return make("document-kind-unknown", f"{checked.path or 'the document'} is a {checked.kind} document, not a {kind}",
                Location(file=checked.path, line=1, column=1, pointer=""))


def compile(design: Source, body: "Source | Body | None" = None, library: "str | Path | Iterable | None" = None,
            *, program: str | Path | None = None, name: str | None = None, repair: bool = True) -> Result:
    """Compile a design to a sewing pattern, as ``d2gc compile`` does (the design rules on the
    body it is compiled on, the garment program, validation, and the search for the parameters
    behind errors that name none, unless ``repair`` is false).

    ``design``: a path, YAML/JSON text or a mapping, or a :class:`d2gc.inputs.design.Design`
    (from :func:`read_design`: its values as they are, compiled as ``d2gc compile`` compiles the
    file it was read from, on that file's body; the design rules run again on the body it is
    compiled on). ``body``: the same sources, or a
    :class:`d2gc.inputs.body.Body`; used when the design has no ``body:`` section of its own
    (default: a ``body.yaml`` beside a design file, else the mean body). ``library``: a folder
    (or several) of garment programs searched before the built-in library; ``program``: an entry
    program instead of the library's ``garment.d2g``, a file (a ``Path``, or a ``str`` ending in
    ``.d2g``) or its text (its imports are looked up in ``library`` and the built-in library).
    ``name``: the pattern's name (default:
    the design file's, or ``garment``)."""
    from d2gc.inputs.body import Body

    given, problems = (body, []) if body is None or isinstance(body, Body) else read_body(body)
    if body is not None and given is None:
        return Result(None, _sorted(problems))
    checked = _design_checked(design, given) if _is_design(design) else _checked(design, given)
    if checked.kind not in (None, "design"):
        return Result(None, _sorted(list(checked.diagnostics) + [_not_a("design", checked)]))
    return _compiled(checked, problems, library, program, name or _pattern_name(design), repair)


def _compiled(checked, problems, library, program, name: str, repair: bool) -> Result:
    from d2gc.pipeline import compile_document
    from d2gc.tools.space import repair_step

    result = compile_document(checked, repair=repair_step("full", limits={}) if repair else None,
                              library_dirs=_library_dirs(library), program=_program(program), name=name)
    diagnostics = list(problems) + list(result.diagnostics)
    if result.pattern is None:
        return Result(None, _sorted(diagnostics))
    if checked.allowance is not None and checked.allowance.edges:
        from d2gc.pattern.emit.printing import design_edge_allowances

        diagnostics += design_edge_allowances(result.pattern, checked)[1]
    errors = tuple(sorted({d.code for d in diagnostics if d.is_error}))
    return Result(Pattern(result.pattern, errors, checked.allowance), _sorted(diagnostics))


def _program(program):
    """A program file's path, or program text (any ``str`` that is not one line ending in .d2g)."""
    from d2gc.pipeline import ProgramText

    if isinstance(program, str) and ("\n" in program or not program.strip().endswith(".d2g")):
        return ProgramText(program)
    return program


def _library_dirs(library) -> tuple:
    if library is None:
        return ()
    if isinstance(library, (str, Path)):
        return (library,)
    if isinstance(library, Mapping):
        raise TypeError("library= takes folders of garment programs (a path or a list of paths)")
    return tuple(library)


def _pattern_name(design: "Source | Design") -> str:
    if _is_design(design):  # a file it was read from is named as that file is, whatever its suffix
        path = None if design.source_path is None else Path(design.source_path)
    else:
        path = design
    if isinstance(path, Path) or (isinstance(path, str) and _names_a_file(path)):
        from d2gc.cli.compile_command import pattern_name

        return pattern_name(Path(path))
    return "garment"


def _sorted(diagnostics: list) -> list:
    from d2gc.diagnostics import sorted_diagnostics

    return sorted_diagnostics(diagnostics)


def drape(pattern: "Pattern | Result | PatternIR | str | Path", body: "str | Path | Any | None" = None, *,
          resolution_cm: float = 1.0, device: str = "cpu", frames: int | None = None):
    """Drape a pattern on a body mesh (Newton cloth on Warp): a
    :class:`d2gc.sim.drape.DrapeResult` (``success``, ``reason``, ``diagnostics``, the draped
    mesh, ``report()``); :func:`d2gc.sim.write_drape` writes its files.

    ``pattern``: a :class:`Pattern`, a :class:`Result`, the pattern IR, or a GarmentCode
    specification JSON file. ``body``: a body mesh file (OBJ/PLY in metres, Y up), a
    :class:`d2gc.sim.BodyMesh`, or None for GarmentCode's mean body (shipped with d2gc).
    Needs the sim extra (``pip install "d2gc[sim]"``): ImportError saying so otherwise."""
    try:
        from d2gc.sim import BodyMesh, read_body_mesh
        from d2gc.sim.bodymesh import default_body_path
        from d2gc.sim.drape import DrapeOptions, drape as drape_pattern
        from d2gc.sim.solver import SimOptions
    except ImportError as exc:
        raise ImportError(f"d2gc.drape needs d2gc's sim extra (pip install \"d2gc[sim]\"): {exc}") from exc
    ir = _pattern_ir(pattern)
    mesh = body if isinstance(body, BodyMesh) else read_body_mesh(body if body is not None else default_body_path())
    sim = SimOptions(device=device) if frames is None else SimOptions(device=device, max_frames=frames)
    try:
        return drape_pattern(ir, mesh, DrapeOptions(resolution_cm, sim))
    except ImportError as exc:  # warp or newton, imported when the cloth is built
        raise ImportError(f"d2gc.drape needs d2gc's sim extra (pip install \"d2gc[sim]\"): {exc}") from exc


def _pattern_ir(pattern) -> "PatternIR":
    if isinstance(pattern, Result):
        if pattern.pattern is None:
            raise ValueError("the compile built no pattern: see Result.diagnostics")
        return pattern.pattern.ir
    if isinstance(pattern, Pattern):
        return pattern.ir
    if isinstance(pattern, (str, Path)):
        from d2gc.pattern.gcjson import read_pattern_file

        ir, problems = read_pattern_file(str(pattern))
        if ir is None:
            raise ValueError("; ".join(f"[{d.code}] {d.message}" for d in problems if d.is_error))
        return ir
    return pattern
