"""d2gc beside GarmentCode v2 on the same corpus designs and bodies: warm, cold and batch.

Both systems do the same work for one design: read the design and body YAML files, build the
pattern, write its specification JSON into a temporary folder.

- ``warm``: each system in its own long-lived worker process (d2gc in this venv, GarmentCode in
  its own, ``--gc-python``), fed one case at a time over a pipe (JSON lines). CPU time is taken
  inside the worker (``time.process_time`` around the work), wall time outside (request to
  answer). Each worker first builds ``--warmup`` other designs of each stratum unmeasured (drawn
  apart from the cases: a long-lived process, such as a dataset generator's, has met every kind of
  garment before, but not the design it is timed on). Cases alternate A/B,
  B/A, so neither system always runs on a cache the other just cooled. The ratio of a case is GarmentCode's time
  over d2gc's in the same round; a stratum's ratio is the median of its cases' ratios.
- ``cold``: one design, the whole process, ``--cold-runs`` times each, alternating: d2gc is
  ``d2gc compile design.yaml --body body.yaml -o OUT --format json``; GarmentCode is one process
  of its Python running this script's ``_garmentcode-run`` loop (imports, build, serialise). CPU
  is ``resource.getrusage(RUSAGE_CHILDREN)`` (user + system) over the process.
- ``batch``: ``--batch-size`` designs (an equal share of each stratum) in one invocation each:
  one ``d2gc compile`` with every design file (each one's ``body.yaml`` beside it), one
  GarmentCode process looping over them.
- cold and batch processes run as an installed program does after its first run: each system's
  modules byte-compiled once, into a cache of its own in the scratch folder
  (``PYTHONPYCACHEPREFIX``; ``PYTHONDONTWRITEBYTECODE`` dropped), by one untimed run of each
  command before the timed ones. Neither system then pays for compiling its source on every
  run, which a wheel install never does and a source checkout does once.

Cases: GarmentCode's reference corpus (``../shared/corpus``, random + sweep, status ``ok``), drawn
deterministically (``--seed``) per stratum from each design's ``meta`` section:

- skirts: no upper garment, a skirt bottom (any waistband);
- pants: no upper garment, Pants;
- sleeveless tops / sleeved tops: an upper garment and no bottom (a waistband allowed); sleeved
  when either side (``left`` when ``left.enable_asym``) has a sleeve;
- dresses: an upper garment over a skirt bottom;
- an upper garment over Pants (a jumpsuit) fits none of the five strata and is left out; the
  summary counts the cases left out.

GarmentCode's venv (numpy < 2; not part of this repository):

    python3 -m venv /tmp/gc-venv && /tmp/gc-venv/bin/pip install "numpy<2" scipy pyyaml \\
        svgpathtools svgwrite cairosvg matplotlib psutil

Internal entry points (started by the benchmark itself): ``_worker d2gc|garmentcode`` and
``_garmentcode-run OUT DESIGN BODY [DESIGN BODY ...]``. Only the standard library is imported at
the top, so GarmentCode's Python can run this file.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import random
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
DEFAULT_CORPUS = SHARED / "corpus"
DEFAULT_GC_SRC = SHARED / "garmentcode-src"
DEFAULT_GC_PYTHON = Path("/tmp/gc-venv/bin/python")
DEFAULT_SUMMARY = REPO / "bench" / "results" / "vs-garmentcode-summary.json"
SUBSETS = ("random", "sweep")
STRATA = ("skirts", "pants", "sleeveless tops", "sleeved tops", "dresses")
LEFT_OUT = "upper over pants"
SYSTEMS = ("d2gc", "garmentcode")
GC_VENV_HINT = ('make it with: python3 -m venv /tmp/gc-venv && /tmp/gc-venv/bin/pip install "numpy<2" scipy '
                "pyyaml svgpathtools svgwrite cairosvg matplotlib psutil   (then --gc-python /tmp/gc-venv/bin/python)")


# ---------------------------------------------------------------- the workers (either venv)

def _d2gc_builder():
    """d2gc's compile as ``d2gc compile`` does it: the design checked with the body beside it,
    rules, compile, validation, the JSON written."""
    from d2gc.inputs.documents import check_path
    from d2gc.pattern.emit import write_outputs
    from d2gc.pipeline import compile_document

    def build(design: str, body: str, out: str, name: str) -> dict:
        from d2gc.inputs.body import read_body
        from d2gc.inputs.source import load_path

        body_doc, _ = load_path(body)
        given, _ = read_body(body_doc)
        checked = check_path(design, given, beside=False)
        written = []

        def write(pattern):
            outcome = write_outputs(pattern, out, ["json"], inputs=[design, body])
            written.extend(outcome.written)
            return list(outcome.diagnostics)

        result = compile_document(checked, write=write, name=name)
        errors = sorted({d.code for d in result.diagnostics if d.is_error})
        return {"ok": bool(written) and not errors, "error": ",".join(errors) or None}

    return build


def _gc_builder():
    """GarmentCode's build as its README runs it: body parameters and the design YAML read,
    ``MetaGarment(...).assembly()``, ``BasicPattern.serialize`` (the specification JSON)."""
    import yaml
    from assets.bodies.body_params import BodyParameters
    from assets.garment_programs.meta_garment import MetaGarment
    from pygarment.pattern.core import BasicPattern

    def build(design: str, body: str, out: str, name: str) -> dict:
        params = BodyParameters(body)
        with open(design, encoding="utf-8") as f:
            values = yaml.safe_load(f)["design"]
        pattern = MetaGarment(name, params, values).assembly()
        folder = BasicPattern.serialize(pattern, out, to_subfolder=True, tag="")
        ok = any(Path(folder).glob("*_specification.json"))
        return {"ok": ok, "error": None if ok else "no specification written"}

    return build


BUILDERS = {"d2gc": _d2gc_builder, "garmentcode": _gc_builder}


def _versions(system: str) -> dict:
    found = {"python": platform.python_version(), "prefix": sys.prefix}
    try:
        import numpy
        found["numpy"] = numpy.__version__
    except ImportError:
        found["numpy"] = None
    if system == "d2gc":
        import d2gc
        found["d2gc"] = d2gc.__version__
    return found


def worker_main(system: str) -> int:
    """Answer one JSON line per request line on the original stdout; whatever the system
    prints goes to stderr, so it cannot break the protocol."""
    channel = os.fdopen(os.dup(sys.stdout.fileno()), "w", buffering=1)
    sys.stdout = sys.stderr
    build = BUILDERS[system]()
    channel.write(json.dumps({"ready": True, "versions": _versions(system)}) + "\n")
    for line in sys.stdin:
        request = json.loads(line)
        started = time.process_time()
        try:
            answer = build(request["design"], request["body"], request["out"], request["name"])
        except Exception as e:  # noqa: BLE001 -- a design a system fails on is a measured outcome, not a stop
            answer = {"ok": False, "error": f"{type(e).__name__}: {e}"[:300]}
        answer["cpu_s"] = time.process_time() - started
        channel.write(json.dumps(answer) + "\n")
    return 0


def garmentcode_run_main(argv: list[str]) -> int:
    """One GarmentCode process building each (design, body) pair into ``OUT``: the cold and batch
    runs' GarmentCode side (its imports included)."""
    out, pairs = argv[0], argv[1:]
    build = _gc_builder()
    failures = 0
    for design, body in zip(pairs[0::2], pairs[1::2]):
        name = Path(design).parent.name
        try:
            failures += not build(design, body, str(Path(out) / name), name)["ok"]
        except Exception as e:  # noqa: BLE001 -- as in worker_main: counted, and the loop goes on
            failures += 1
            print(f"{design}: {type(e).__name__}: {e}", file=sys.stderr)
    return 1 if failures else 0


# ---------------------------------------------------------------- cases and strata

SKIRTS = frozenset({"SkirtCircle", "AsymmSkirtCircle", "GodetSkirt", "Skirt2", "SkirtManyPanels", "PencilSkirt",
                    "SkirtLevels"})


def _has_sleeves(design: dict) -> bool:
    sides = [design["sleeve"]]
    if design.get("left", {}).get("enable_asym", {}).get("v"):
        sides.append(design["left"]["sleeve"])
    return any(not side["sleeveless"]["v"] for side in sides)


def stratum_of(design: dict) -> str | None:
    """The stratum of a GarmentCode design (its ``design`` section), or None for the combinations
    the five strata do not cover (see the module's docstring)."""
    meta = design["meta"]
    upper, bottom = meta["upper"]["v"], meta["bottom"]["v"]
    if upper is None:
        return "skirts" if bottom in SKIRTS else "pants" if bottom == "Pants" else None
    if bottom is None:
        return "sleeved tops" if _has_sleeves(design) else "sleeveless tops"
    return "dresses" if bottom in SKIRTS else None


def corpus_strata(corpus: Path) -> tuple[dict[str, list[Path]], dict[str, int]]:
    """Every ``ok`` case folder of the corpus by stratum (sorted by name), and how many were left out."""
    import yaml

    strata: dict[str, list[Path]] = {s: [] for s in STRATA}
    left_out: dict[str, int] = {}
    for subset in SUBSETS:
        for folder in sorted((corpus / subset).iterdir()):
            meta = json.loads((folder / "meta.json").read_text())
            if meta.get("status") != "ok":
                continue
            design = yaml.safe_load((folder / "design.yaml").read_text())["design"]
            stratum = stratum_of(design)
            if stratum is None:
                left_out[LEFT_OUT] = left_out.get(LEFT_OUT, 0) + 1
            else:
                strata[stratum].append(folder)
    return strata, left_out


def draw(strata: dict[str, list[Path]], n: int, seed: int) -> dict[str, list[Path]]:
    """``n`` cases per stratum (all of them where there are fewer), the same for the same seed."""
    rng = random.Random(seed)
    return {s: sorted(rng.sample(folders, min(n, len(folders))), key=lambda p: (p.parent.name, p.name))
            for s, folders in strata.items()}


def warmup_draw(strata: dict[str, list[Path]], plan: dict[str, list[Path]], n: int, seed: int) -> dict[str, list[Path]]:
    """``n`` cases per stratum that the measured ``plan`` does not hold: the designs a warm worker
    builds before it is measured, so that it has met the stratum's kinds of garment without having
    built the very designs it is timed on."""
    rest = {s: [f for f in folders if f not in set(plan[s])] for s, folders in strata.items()}
    return draw(rest, n, seed + 1)


# ---------------------------------------------------------------- statistics

def quantile(values: list[float], q: float) -> float | None:
    """Linear interpolation between the closest ranks (numpy's default)."""
    if not values:
        return None
    ordered = sorted(values)
    pos = (len(ordered) - 1) * q
    low = int(pos)
    high = min(low + 1, len(ordered) - 1)
    return ordered[low] + (ordered[high] - ordered[low]) * (pos - low)


def spread(values: list[float]) -> dict:
    return {"n": len(values), "median": quantile(values, 0.5), "p95": quantile(values, 0.95)}


# ---------------------------------------------------------------- warm

class Worker:
    """One system's long-lived worker process."""

    def __init__(self, system: str, python: str, env: dict, log: Path):
        self.system = system
        self.log = open(log, "w")  # noqa: SIM115 -- the worker's stderr, open as long as the worker runs
        self.process = subprocess.Popen([python, str(Path(__file__).resolve()), "_worker", system],
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.log,
                                        text=True, bufsize=1, env=env)
        hello = self._answer()
        self.versions = hello["versions"]

    def _answer(self) -> dict:
        line = self.process.stdout.readline()
        if not line:
            self.log.flush()
            tail = Path(self.log.name).read_text(errors="replace")[-2000:]
            raise SystemExit(f"vs_garmentcode: the {self.system} worker stopped; its last output:\n{tail}")
        return json.loads(line)

    def build(self, folder: Path, out: Path) -> dict:
        request = {"design": str(folder / "design.yaml"), "body": str(folder / "body.yaml"),
                   "out": str(out), "name": folder.name}
        started = time.perf_counter()
        self.process.stdin.write(json.dumps(request) + "\n")
        answer = self._answer()
        answer["wall_s"] = time.perf_counter() - started
        return answer

    def close(self) -> None:
        self.process.stdin.close()
        self.process.wait(timeout=60)
        self.log.close()


def gc_env(gc_src: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(gc_src)
    return env


def run_warm(plan: dict[str, list[Path]], warmup: dict[str, list[Path]], args,
             scratch: Path) -> tuple[dict, dict]:
    workers = {"d2gc": Worker("d2gc", sys.executable, dict(os.environ), scratch / "d2gc-worker.log"),
               "garmentcode": Worker("garmentcode", str(args.gc_python), gc_env(args.gc_src),
                                     scratch / "garmentcode-worker.log")}
    try:
        # a long-lived worker has built garments of each stratum before: other designs, unmeasured
        for stratum, folders in warmup.items():
            for number, folder in enumerate(folders):
                for system, worker in workers.items():
                    worker.build(folder, scratch / "warmup" / system / f"{stratum}-{number}")
        rows, turn = [], 0
        for round_no in range(args.rounds):
            for stratum, folders in plan.items():
                for folder in folders:
                    order = SYSTEMS if turn % 2 == 0 else SYSTEMS[::-1]
                    turn += 1
                    row = {"stratum": stratum, "case": f"{folder.parent.name}/{folder.name}", "round": round_no,
                           "first": order[0]}
                    for system in order:
                        out = scratch / "warm" / system / f"{round_no}-{folder.parent.name}-{folder.name}"
                        row[system] = workers[system].build(folder, out)
                    rows.append(row)
                    _progress("warm", row)
    finally:
        for worker in workers.values():
            worker.close()
    return summarise_rows(rows, ("cpu_s", "wall_s")), {s: w.versions for s, w in workers.items()}


def _progress(mode: str, row: dict) -> None:
    d, g = row["d2gc"], row["garmentcode"]
    print(f"  {mode} {row['stratum']:16} {row['case']:55} d2gc {d['cpu_s'] * 1e3:8.1f} ms  "
          f"garmentcode {g['cpu_s'] * 1e3:9.1f} ms CPU", file=sys.stderr, flush=True)


def summarise_rows(rows: list[dict], measures: tuple[str, ...]) -> dict:
    """Per stratum: each system's median and p95 of each measure over the cases both built, and
    the median of the per-case ratios (GarmentCode / d2gc) from the same round."""
    out = {}
    for stratum in STRATA:
        mine = [r for r in rows if r["stratum"] == stratum]
        both = [r for r in mine if r["d2gc"]["ok"] and r["garmentcode"]["ok"]]
        entry = {"cases": len(mine), "both_built": len(both),
                 "failures": {s: [f"{r['case']}: {r[s]['error']}" for r in mine if not r[s]["ok"]] for s in SYSTEMS}}
        for measure in measures:
            for system in SYSTEMS:
                entry.setdefault(system, {})[measure] = spread([r[system][measure] for r in both])
            ratios = [r["garmentcode"][measure] / r["d2gc"][measure] for r in both if r["d2gc"][measure] > 0]
            entry[f"ratio_{measure}"] = spread(ratios)
        out[stratum] = entry
    return out


# ---------------------------------------------------------------- cold and batch (whole processes)

def d2gc_command() -> list[str]:
    script = Path(sys.executable).with_name("d2gc")
    return [str(script)] if script.exists() else [sys.executable, "-m", "d2gc"]


def timed_process(command: list[str], env: dict | None = None) -> dict:
    """One whole process: its wall time and CPU (user + system) from RUSAGE_CHILDREN."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          check=False)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"ok": done.returncode == 0, "error": None if done.returncode == 0 else done.stderr[-300:],
            "cpu_s": cpu, "wall_s": wall}


def compiled_env(env: dict | None, system: str, scratch: Path) -> dict:
    """``env`` (default: this process's) with the system's own bytecode cache under ``scratch``."""
    env = dict(os.environ if env is None else env)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(scratch / "pycache" / system)
    return env


def cold_commands(folders: list[Path], out: Path, args) -> dict[str, tuple[list[str], dict]]:
    """Each system's one invocation over ``folders``: d2gc's CLI, GarmentCode's loop, each with
    its bytecode cache (:func:`compiled_env`; ``args.scratch``)."""
    if len(folders) == 1:
        d2gc = [*d2gc_command(), "compile", str(folders[0] / "design.yaml"), "--body", str(folders[0] / "body.yaml"),
                "-o", str(out / "d2gc"), "--format", "json"]
    else:
        d2gc = [*d2gc_command(), "compile", *(str(f / "design.yaml") for f in folders),
                "-o", str(out / "d2gc"), "--format", "json"]
    pairs = [str(f / name) for f in folders for name in ("design.yaml", "body.yaml")]
    gc = [str(args.gc_python), str(Path(__file__).resolve()), "_garmentcode-run", str(out / "garmentcode"), *pairs]
    return {"d2gc": (d2gc, compiled_env(None, "d2gc", args.scratch)),
            "garmentcode": (gc, compiled_env(gc_env(args.gc_src), "garmentcode", args.scratch))}


def compile_bytecode(folder: Path, args, scratch: Path) -> None:
    """One untimed run of each system's command, so its bytecode cache is written."""
    for system, command in cold_commands([folder], scratch / "bytecode", args).items():
        done = timed_process(*command)
        if not done["ok"]:
            print(f"  {system}'s bytecode run failed: {done['error']}", file=sys.stderr, flush=True)


def run_cold(plan: dict[str, list[Path]], args, scratch: Path) -> dict:
    rows, turn = [], 0
    for stratum, folders in plan.items():
        for folder in folders[:args.cold_cases]:
            for run_no in range(args.cold_runs):
                order = SYSTEMS if turn % 2 == 0 else SYSTEMS[::-1]
                turn += 1
                commands = cold_commands([folder], scratch / "cold" / f"{stratum}-{folder.name}-{run_no}", args)
                row = {"stratum": stratum, "case": f"{folder.parent.name}/{folder.name}", "round": run_no}
                for system in order:
                    row[system] = timed_process(*commands[system])
                rows.append(row)
                _progress("cold", row)
    return summarise_rows(rows, ("cpu_s", "wall_s"))


def batch_plan(plan: dict[str, list[Path]], size: int) -> list[Path]:
    """``size`` designs taken in turn from each stratum's draw."""
    queues = [list(folders) for folders in plan.values() if folders]
    chosen: list[Path] = []
    while len(chosen) < size and any(queues):
        for queue in queues:
            if queue and len(chosen) < size:
                chosen.append(queue.pop(0))
    return chosen


def run_batch(plan: dict[str, list[Path]], args, scratch: Path) -> dict:
    folders = batch_plan(plan, args.batch_size)
    rows = []
    for run_no in range(args.batch_runs):
        order = SYSTEMS if run_no % 2 == 0 else SYSTEMS[::-1]
        commands = cold_commands(folders, scratch / "batch" / str(run_no), args)
        row = {"round": run_no, "first": order[0]}
        for system in order:
            row[system] = timed_process(*commands[system])
        print(f"  batch {run_no}: d2gc {row['d2gc']['cpu_s']:.2f} s, garmentcode {row['garmentcode']['cpu_s']:.2f} s CPU",
              file=sys.stderr, flush=True)
        rows.append(row)
    entry = {"designs": len(folders), "runs": len(rows),
             "failures": {s: [r[s]["error"] for r in rows if not r[s]["ok"]] for s in SYSTEMS}}
    for measure in ("cpu_s", "wall_s"):
        for system in SYSTEMS:
            entry.setdefault(system, {})[measure] = spread([r[system][measure] for r in rows])
        entry[f"ratio_{measure}"] = spread([r["garmentcode"][measure] / r["d2gc"][measure] for r in rows
                                            if r["d2gc"][measure] > 0])
    return entry


# ---------------------------------------------------------------- the report

def machine() -> dict:
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": model, "cores": os.cpu_count(), "system": platform.platform(),
            "load_average_at_start": [round(x, 2) for x in os.getloadavg()]}


def garmentcode_version(gc_src: Path) -> str | None:
    """GarmentCode's commit as its source folder's README records it (the folder is no git checkout)."""
    try:
        found = re.search(r"commit ([0-9a-f]{7,40})", (gc_src / "README.md").read_text())
    except OSError:
        return None
    return f"v2, commit {found.group(1)}" if found else None


def _ms(value: float | None) -> str:
    return "-" if value is None else f"{value * 1e3:.1f}"


def _x(value: float | None) -> str:
    return "-" if value is None else f"{value:.0f}x" if value >= 10 else f"{value:.1f}x"


def print_strata(title: str, table: dict, stream) -> None:
    stream.write(f"\n{title} (ms; median / p95 over the cases both built; ratio = median of per-case "
                 f"GarmentCode/d2gc)\n")
    stream.write(f"{'stratum':16} {'n':>3}  {'d2gc CPU':>15}  {'GC CPU':>17}  {'ratio CPU':>9}  "
                 f"{'d2gc wall':>15}  {'GC wall':>17}  {'ratio wall':>10}\n")
    for stratum, e in table.items():
        d, g = e["d2gc"], e["garmentcode"]
        stream.write(
            f"{stratum:16} {e['both_built']:>3}  "
            f"{_ms(d['cpu_s']['median']):>7}/{_ms(d['cpu_s']['p95']):>7}  "
            f"{_ms(g['cpu_s']['median']):>8}/{_ms(g['cpu_s']['p95']):>8}  {_x(e['ratio_cpu_s']['median']):>9}  "
            f"{_ms(d['wall_s']['median']):>7}/{_ms(d['wall_s']['p95']):>7}  "
            f"{_ms(g['wall_s']['median']):>8}/{_ms(g['wall_s']['p95']):>8}  {_x(e['ratio_wall_s']['median']):>10}\n")
        for system, failed in e["failures"].items():
            for f in failed:
                stream.write(f"    {system} failed: {f}\n")


def print_batch(entry: dict, stream) -> None:
    d, g = entry["d2gc"], entry["garmentcode"]
    stream.write(f"\nbatch: {entry['designs']} designs in one invocation, {entry['runs']} run(s), median s\n"
                 f"  d2gc        CPU {d['cpu_s']['median']:.2f}  wall {d['wall_s']['median']:.2f}\n"
                 f"  garmentcode CPU {g['cpu_s']['median']:.2f}  wall {g['wall_s']['median']:.2f}\n"
                 f"  ratio       CPU {_x(entry['ratio_cpu_s']['median'])}  wall {_x(entry['ratio_wall_s']['median'])}\n")
    for system, failed in entry["failures"].items():
        for f in failed:
            stream.write(f"    {system} failed: {f}\n")


# ---------------------------------------------------------------- main

def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        description="d2gc beside GarmentCode v2 on the same corpus designs: warm in-process workers, cold whole "
                    "processes and a batch, per stratum (skirts, pants, sleeveless tops, sleeved tops, dresses)",
        epilog="GarmentCode runs from its own venv (numpy < 2); " + GC_VENV_HINT)
    p.add_argument("mode", choices=("warm", "cold", "batch", "all"), help="what to measure")
    p.add_argument("--cases", type=int, default=10, help="cases per stratum for warm, drawn from (default 10)")
    p.add_argument("--rounds", type=int, default=1, help="warm: times each case is built by each system (default 1)")
    p.add_argument("--warmup", type=int, default=10,
                   help="warm: other designs per stratum each worker builds, unmeasured, before the cases (default 10)")
    p.add_argument("--cold-cases", type=int, default=1, help="cold: cases per stratum (default 1)")
    p.add_argument("--cold-runs", type=int, default=3, help="cold: whole-process runs per case and system (default 3)")
    p.add_argument("--batch-size", type=int, default=40, help="batch: designs in one invocation (default 40)")
    p.add_argument("--batch-runs", type=int, default=1, help="batch: invocations per system (default 1)")
    p.add_argument("--seed", type=int, default=25, help="the draw of the cases (default 25)")
    p.add_argument("--gc-python", type=Path, default=DEFAULT_GC_PYTHON,
                   help=f"the Python of GarmentCode's venv (default {DEFAULT_GC_PYTHON})")
    p.add_argument("--gc-src", type=Path, default=DEFAULT_GC_SRC, help="GarmentCode's source (default ../shared/garmentcode-src)")
    p.add_argument("--corpus", type=Path, default=DEFAULT_CORPUS, help="the reference corpus (default ../shared/corpus)")
    p.add_argument("--summary", type=Path, default=DEFAULT_SUMMARY,
                   help="summary JSON to write (default bench/results/vs-garmentcode-summary.json); - for none")
    args = p.parse_args(argv)
    if min(args.cases, args.rounds, args.cold_cases, args.cold_runs, args.batch_size, args.batch_runs) < 1:
        p.error("counts must be at least 1")
    if args.warmup < 0:
        p.error("--warmup must be 0 or more")
    return args


def check_setup(args) -> str | None:
    """What is missing to run the benchmark, as one message; None when all is there."""
    if importlib.util.find_spec("d2gc") is None:
        return f"d2gc is not installed in {sys.executable}: run the benchmark with d2gc's venv active"
    if not (args.corpus / "random").is_dir():
        return f"no reference corpus at {args.corpus} (GarmentCode's corpus beside the repository; --corpus)"
    if not (args.gc_src / "pygarment").is_dir():
        return f"no GarmentCode source at {args.gc_src} (--gc-src)"
    if not args.gc_python.exists():
        return f"no GarmentCode venv Python at {args.gc_python}; {GC_VENV_HINT}"
    probe = subprocess.run([str(args.gc_python), "-c", "import numpy, scipy, yaml, svgpathtools, pygarment"],
                           env=gc_env(args.gc_src), capture_output=True, text=True, check=False)
    if probe.returncode != 0:
        return (f"{args.gc_python} cannot import GarmentCode's needs: {probe.stderr.strip().splitlines()[-1:]}; "
                f"{GC_VENV_HINT}")
    return None


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    missing = check_setup(args)
    if missing:
        print(f"vs_garmentcode: {missing}", file=sys.stderr)
        return 2
    strata, left_out = corpus_strata(args.corpus)
    plan = draw(strata, args.cases, args.seed)
    summary = {"benchmark": "bench/vs_garmentcode.py", "date_utc": time.strftime("%Y-%m-%dT%H:%MZ", time.gmtime()),
               "command": "python bench/vs_garmentcode.py " + " ".join(argv if argv is not None else sys.argv[1:]),
               "machine": machine(),
               "versions": {},
               "cases": {s: {"available": len(strata[s]), "drawn": [f"{f.parent.name}/{f.name}" for f in plan[s]]}
                         for s in STRATA},
               "left_out": left_out,
               "work": "read the design and body YAML files, build, write the specification JSON to a temp folder"}
    with tempfile.TemporaryDirectory(prefix="vs-garmentcode-") as tmp:
        scratch = Path(tmp)
        if args.mode in ("warm", "all"):
            warmup = warmup_draw(strata, plan, args.warmup, args.seed)
            summary["warmup"] = {s: [f"{f.parent.name}/{f.name}" for f in folders] for s, folders in warmup.items()}
            summary["warm"], venvs = run_warm(plan, warmup, args, scratch)
            summary["versions"].update(venvs)
            print_strata("warm, per design in a long-lived worker", summary["warm"], sys.stdout)
        args.scratch = scratch
        if args.mode in ("cold", "batch", "all"):
            compile_bytecode(next(f for folders in plan.values() for f in folders), args, scratch)
            summary["bytecode"] = "each system's modules byte-compiled once before the timed processes"
        if args.mode in ("cold", "all"):
            summary["cold"] = run_cold(plan, args, scratch)
            summary["cold_settings"] = {"cases_per_stratum": args.cold_cases, "runs": args.cold_runs,
                                        "d2gc": "d2gc compile DESIGN --body BODY -o OUT --format json"}
            print_strata("cold, one design per whole process", summary["cold"], sys.stdout)
        if args.mode in ("batch", "all"):
            summary["batch"] = run_batch(plan, args, scratch)
            print_batch(summary["batch"], sys.stdout)
    if "d2gc" not in summary["versions"]:
        summary["versions"].update(_process_versions(args))
    summary["versions"]["garmentcode"]["source"] = garmentcode_version(args.gc_src)
    if str(args.summary) != "-":
        args.summary.parent.mkdir(parents=True, exist_ok=True)
        args.summary.write_text(json.dumps(summary, indent=1) + "\n")
        print(f"\nwrote {args.summary}")
    return 0


def _process_versions(args) -> dict:
    """Both venvs' versions when no warm worker reported them."""
    probe = "import json, sys; sys.argv = ['x']; import vs_garmentcode as v; print(json.dumps(v._versions(sys.argv[1])))"
    found = {}
    for system, python, env in (("d2gc", sys.executable, dict(os.environ)),
                                ("garmentcode", str(args.gc_python), gc_env(args.gc_src))):
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(Path(__file__).parent), env.get("PYTHONPATH")]))
        done = subprocess.run([python, "-c", probe.replace("sys.argv[1]", repr(system))], env=env,
                              capture_output=True, text=True, check=False)
        found[system] = json.loads(done.stdout) if done.returncode == 0 else {"error": done.stderr[-200:]}
    return found


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "_worker":
        sys.exit(worker_main(sys.argv[2]))
    if len(sys.argv) > 2 and sys.argv[1] == "_garmentcode-run":
        sys.exit(garmentcode_run_main(sys.argv[2:]))
    sys.exit(main())
