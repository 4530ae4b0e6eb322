"""``d2gc stats PATH...``: panels per pattern, edges per panel and stitches per pattern (mean and
standard deviation), overall and per garment type, as a text table or JSON.

Exit codes: 0 every input counted, 1 some designs did not compile (listed, not counted),
2 a path is missing.
"""

from __future__ import annotations

import argparse
import json

from d2gc.cli.app import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, Streams
from d2gc.diagnostics.render import JSON_FORMAT_VERSION


def configure_stats(p: argparse.ArgumentParser) -> None:
    p.add_argument("paths", nargs="+", metavar="PATH", help="design files, pattern JSON files, or folders of them")
    p.add_argument("--patterns", action="store_true",
                   help="count GarmentCode specification JSON files (*specification*.json) found in folders "
                        "instead of compiling the designs there")
    p.add_argument("--library", action="append", metavar="DIR", help="extra garment library folder (repeatable)")
    p.add_argument("--program", help="compile with this garment program instead of the library's garment.d2g")
    p.add_argument("--format", choices=("text", "json"), default="text", help="output format (default text)")


def _cell(stats: dict) -> str:
    if stats["mean"] is None:
        return "-"
    return f"{stats['mean']:.2f} ± {stats['std']:.2f}"


def format_table(report: dict) -> str:
    header = ("garment type", "patterns", "panels/pattern", "edges/panel", "stitches/pattern")
    rows = [(g["garment_type"], str(g["patterns"]), _cell(g["panels_per_pattern"]), _cell(g["edges_per_panel"]),
             _cell(g["stitches_per_pattern"])) for g in report["groups"]]
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    lines = ["  ".join(cell.ljust(w) if i == 0 else cell.rjust(w) for i, (cell, w) in enumerate(zip(row, widths)))
             for row in [header, *rows]]
    lines.insert(1, "  ".join("-" * w for w in widths))
    for failed in report["failed"]:
        lines.append(f"not counted: {failed['path']} ({', '.join(failed['codes']) or 'no pattern'})")
    lines.append("mean ± standard deviation (population); garment type = meta.upper+meta.wb+meta.bottom")
    return "\n".join(lines) + "\n"


def run_stats(args: argparse.Namespace, streams: Streams) -> int:
    from d2gc.tools.stats import collect

    result = collect(args.paths, patterns=args.patterns, library_dirs=args.library or (), program=args.program)
    report = {"version": JSON_FORMAT_VERSION, **result.to_json()}
    if args.format == "json":
        streams.stdout.write(json.dumps(report, indent=2, ensure_ascii=False, allow_nan=False) + "\n")
    else:
        streams.stdout.write(format_table(report))
    if result.io_failure:
        return EXIT_USAGE
    return EXIT_ERRORS if result.failures else EXIT_OK
