"""Physics-based editing: loosen a garment where its drape is tight, from numbers, not pixels.

The drape report gives every panel's contact pressure (the body's penalty force over the cloth's
area, Pa) and strain (the largest principal stretch - 1) (:mod:`d2gc.sim.maps`). A panel is
tight when the pressure over 1 % of its area, or the strain over 5 % of it, passes a threshold
(:class:`Tightness`): not the single largest values, which a few triangles pressed into the body
set at a coarse resolution. The parameter table below says which design parameters set the
width of each kind of panel; of those the design's garment reads
(:func:`d2gc.inputs.rules.parameter_read`), each is moved a fixed share of its range towards its
loose end, the design compiled and draped again, and the result kept only if it lowers the score
(the largest ``pressure_p99`` over all panels). No language model is involved, and every step is
deterministic (the CPU drape is).

The thresholds were read off coarse (4 cm) CPU drapes on the mean body: the example pencil
skirt has pressure_p99 of at most 8 kPa on every panel (its waistband, which holds it up, the
highest), the loose t-shirt at most 19 kPa (its drape at 4 cm pokes into the body at the
shoulders), and a pencil skirt whose hem is 0.6 times the hips 37 kPa on both skirt panels;
strain_p95 stays below 12 % on the first two and reaches 16 % on the tight skirt.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.inputs.design import Design
from d2gc.inputs.params import BY_PATH, Kind
from d2gc.inputs.rules import parameter_read


@dataclass(frozen=True)
class Tightness:
    """When a panel is tight: its ``pressure_p99`` (Pa) or its ``strain_p95`` passes these."""

    pressure_pa: float = 25000.0
    strain: float = 0.20


@dataclass(frozen=True)
class Widening:
    """A parameter that widens a panel as it rises: ``alternatives`` in order of preference
    (the left half's own parameter of an asymmetric top first); the first the garment reads is
    moved."""

    alternatives: tuple[str, ...]


def _w(*paths: str) -> Widening:
    return Widening(tuple(paths))


#: panel name -> the parameters that set its width (GarmentCode's panel names, d2gc/library)
PANEL_WIDTHS: tuple[tuple[re.Pattern, tuple[Widening, ...]], ...] = (
    (re.compile(r"^left_[fb]torso$"), (_w("left.shirt.width", "shirt.width"), _w("left.shirt.flare", "shirt.flare"))),
    (re.compile(r"^right_[fb]torso$"), (_w("shirt.width"), _w("shirt.flare"))),
    (re.compile(r"^left_sleeve_[fb]$"), (_w("left.sleeve.end_width", "sleeve.end_width"),)),
    (re.compile(r"^right_sleeve_[fb]$"), (_w("sleeve.end_width"),)),
    (re.compile(r"^sl_(left|right)_cuff_[fb]$"), (_w("sleeve.cuff.skirt_flare"),)),
    (re.compile(r"^skirt_(front|back)(_\d+)?$"),
     (_w("pencil-skirt.flare"), _w("skirt.flare"), _w("flare-skirt.suns"), _w("levels-skirt.level_ruffle"))),
    (re.compile(r"^pant_[fb]_[rl]$"), (_w("pants.width"), _w("pants.flare"))),
    (re.compile(r"^pant_[rl]_cuff_[fb]$"), (_w("pants.cuff.skirt_flare"),)),
    (re.compile(r"^wb_(front|back)$"), (_w("waistband.waist"),)),
)

#: the share of a parameter's range one round moves it
STEP_SHARE = 0.2


@dataclass(frozen=True)
class FitOptions:
    rounds: int = 3
    resolution_cm: float = 4.0
    frames: int | None = None
    device: str = "cpu"
    tightness: Tightness = field(default_factory=Tightness)
    step_share: float = STEP_SHARE


@dataclass(frozen=True)
class Measured:
    """One design compiled and draped: its per-panel numbers (the drape report's ``panels``),
    whether the drape succeeded, and the compile's errors (a design that does not compile has
    no panels)."""

    design: Design
    panels: Mapping[str, Mapping[str, float]]
    drape_success: bool = False
    drape_reason: str | None = None
    errors: tuple[Diagnostic, ...] = ()

    @property
    def score(self) -> float:
        """The largest ``pressure_p99`` over all panels (Pa); infinite without a drape."""
        return max((p["pressure_p99"] for p in self.panels.values()), default=float("inf"))

    @property
    def max_pressure(self) -> float:
        """The largest contact pressure of any triangle (Pa); infinite without a drape."""
        return max((p["pressure_max"] for p in self.panels.values()), default=float("inf"))

    def to_dict(self) -> dict:
        return {"score_pa": _rounded(self.score), "max_pressure_pa": _rounded(self.max_pressure),
                "drape_success": self.drape_success,
                "drape_failure": self.drape_reason,
                "panels": {name: {k: _rounded(v) for k, v in stats.items() if k != "name"}
                           for name, stats in self.panels.items()},
                "errors": [d.code for d in self.errors]}


def _rounded(value: Any) -> Any:
    if isinstance(value, float):
        return round(value, 1) if abs(value) >= 100 else round(value, 4)
    return value


@dataclass(frozen=True)
class Round:
    changes: Mapping[str, tuple[Any, Any]]  # param -> (before, after)
    tight: tuple[str, ...]
    measured: Measured
    kept: bool


@dataclass(frozen=True)
class FitResult:
    before: Measured
    after: Measured  # the best design found (the input's when nothing helped)
    rounds: tuple[Round, ...]
    diagnostics: tuple[Diagnostic, ...]

    @property
    def design(self) -> Design:
        return self.after.design

    def changes(self) -> dict[str, tuple[Any, Any]]:
        """param -> (the input's value, the fitted value), for every parameter that moved."""
        return {path: (self.before.design[path], self.after.design[path]) for path in self.after.design.values
                if self.after.design[path] != self.before.design[path]}

    def to_dict(self) -> dict:
        return {
            "score": "the largest pressure_p99 over all panels (Pa: the pressure 1 % of a panel's area exceeds), "
                     "on the drape at the fit's resolution",
            "before": self.before.to_dict(), "after": self.after.to_dict(),
            "changes": {p: {"from": a, "to": b} for p, (a, b) in self.changes().items()},
            "rounds": [{"tight_panels": list(r.tight), "kept": r.kept,
                        "changes": {p: {"from": a, "to": b} for p, (a, b) in r.changes.items()},
                        "score_pa": _rounded(r.measured.score),
                        "max_pressure_pa": _rounded(r.measured.max_pressure)} for r in self.rounds],
            "diagnostics": [d.to_dict() for d in self.diagnostics],
        }


def tight_panels(panels: Mapping[str, Mapping[str, float]], tightness: Tightness) -> tuple[str, ...]:
    """The panels whose pressure_p99 or strain_p95 passes the thresholds, tightest first."""
    tight = [name for name, p in panels.items()
             if p["pressure_p99"] > tightness.pressure_pa or p["strain_p95"] > tightness.strain]
    return tuple(sorted(tight, key=lambda name: -panels[name]["pressure_p99"]))


def widenings_of(panel: str) -> tuple[Widening, ...]:
    return next((widths for pattern, widths in PANEL_WIDTHS if pattern.match(panel)), ())


def loosened(design: Design, panels: Sequence[str], step_share: float = STEP_SHARE) -> dict[str, Any]:
    """param -> its loosened value, for every parameter that widens one of ``panels``, the
    garment reads, and is not at its loose end already (each moved once, however many panels
    it widens)."""
    moves: dict[str, Any] = {}
    for panel in panels:
        for widening in widenings_of(panel):
            path = next((p for p in widening.alternatives if parameter_read(design, p)[0]), None)
            if path is None or path in moves:
                continue
            value = _raised(path, design[path], step_share)
            if value != design[path]:
                moves[path] = value
    return moves


def _raised(path: str, value: Any, step_share: float) -> Any:
    """``value`` moved ``step_share`` of the parameter's range up, to at most its top; integers
    at least by one, floats to two decimals (what a person writes in a design file)."""
    param = BY_PATH[path]
    span = float(param.high) - float(param.low)
    if param.kind is Kind.INT:
        return int(min(param.high, value + max(1, round(step_share * span))))
    return round(min(float(param.high), float(value) + step_share * span), 2)


#: design -> Measured: compile and drape (:func:`drape_measure`; tests give their own)
Measure = Callable[[Design], Measured]


def fit(design: Design, measure: Measure, options: FitOptions = FitOptions()) -> FitResult:
    """Loosen ``design`` where ``measure`` finds it tight, at most ``options.rounds`` times;
    each round moves every parameter of the tight panels one step and is kept only when it
    lowers the score (:attr:`Measured.score`). Stops early when no panel is tight, no parameter can
    move, or a round does not help."""
    before = measure(design)
    if before.errors or not before.panels:
        return FitResult(before, before, (), before.errors)
    best, rounds, notes = before, [], []
    for _ in range(options.rounds):
        tight = tight_panels(best.panels, options.tightness)
        if not tight:
            notes.append(_nothing_tight(best, options.tightness) if best is before else None)
            break
        moves = loosened(best.design, tight, options.step_share)
        if not moves:
            notes.append(_nothing_to_move(tight))
            break
        candidate = measure(best.design.with_values(moves))
        kept = not candidate.errors and candidate.score < best.score
        rounds.append(Round({p: (best.design[p], v) for p, v in moves.items()}, tight, candidate, kept))
        if not kept:
            break
        best = candidate
    if best is before and rounds:
        notes.append(_not_improved(before, rounds[-1]))
    return FitResult(before, best, tuple(rounds), tuple(n for n in notes if n is not None))


def _nothing_tight(measured: Measured, tightness: Tightness) -> Diagnostic:
    return make("fit-nothing-tight", f"no panel is tight: the largest pressure over 1 % of a panel is "
                f"{measured.score:.0f} Pa (tight above {tightness.pressure_pa:.0f} Pa, or above "
                f"{100 * tightness.strain:.0f} % strain over 5 % of a panel)", Location(), score_pa=measured.score)


def _nothing_to_move(tight: Sequence[str]) -> Diagnostic:
    return make("fit-nothing-to-loosen", f"the tight panels ({', '.join(tight)}) have no width parameter that "
                "the garment reads and that is below its loose end", Location(), panels=list(tight))


def _not_improved(before: Measured, last: Round) -> Diagnostic:
    params = sorted(last.changes)
    return make("fit-not-improved", f"loosening {', '.join(params)} did not lower the contact pressure "
                f"(pressure_p99 {before.score:.0f} Pa before, {last.measured.score:.0f} Pa after): "
                "the design is kept as it was",
                Location(), params=params, before_pa=before.score, after_pa=last.measured.score)


def drape_measure(body_mesh, body=None, options: FitOptions = FitOptions()) -> Measure:
    """The :data:`Measure` of the real pipeline: :func:`d2gc.compile` on ``body`` (measurements;
    None: the mean body) and :func:`d2gc.drape` on ``body_mesh`` at the fit's resolution."""
    import d2gc

    def measure(design: Design) -> Measured:
        result = d2gc.compile(design.to_plain(), body=body)
        if not result.ok:
            return Measured(design, {}, errors=tuple(result.errors))
        draped = d2gc.drape(result, body_mesh, resolution_cm=options.resolution_cm, device=options.device,
                            frames=options.frames)
        # a drape that failed its checks still has its numbers; one that was not simulated (a
        # panel that cannot be meshed, no simulator) has none, and its diagnostics say why
        return Measured(design, draped.report().get("panels", {}), draped.success, draped.reason,
                        () if draped.maps is not None else tuple(draped.diagnostics))

    return measure
