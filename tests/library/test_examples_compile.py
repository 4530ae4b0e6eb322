"""The newcomer designs in examples/: each compiles cleanly and its committed SVG is today's output.

``d2gc compile examples -o DIR`` must report no errors and no warnings, and no infos beyond
``EXPECTED_INFOS`` (these are the designs people copy first), and ``examples/<name>.svg`` (shown in the README's
gallery) must be byte-identical to the SVG it writes now. After a deliberate change to the
library or the SVG emitter, refresh them with
``d2gc compile examples -o /tmp/ex && for f in /tmp/ex/*/*_pattern.svg; do n=$(basename $(dirname $f)); cp $f examples/$n.svg; done``.
"""

import io
import json
from pathlib import Path

import pytest

from d2gc.cli import run

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"
#: what issue 4 asks examples/ to show
REQUIRED = {"t-shirt", "hoodie", "fitted-dress", "jumpsuit", "pencil-skirt", "pants", "tiered-skirt"}
#: the only notes the examples may give: none (a band on a bottom at rise 1 is how a band sits,
#: not a note; skirt-with-waistband, of which tests/golden/compile is made, keeps those defaults)
EXPECTED_INFOS: dict[str, list[str]] = {}


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    out = tmp_path_factory.mktemp("examples")
    stdout, stderr = io.StringIO(), io.StringIO()
    code = run(["compile", str(EXAMPLES), "-o", str(out), "--diagnostics", "json"], stdout, stderr)
    return code, json.loads(stdout.getvalue()), out


def _names():
    # mean-body.yaml is the default body, as `d2gc body --example` prints it, not a design
    return sorted(p.stem for p in EXAMPLES.glob("*.yaml") if p.name != "mean-body.yaml")


def test_the_examples_cover_the_first_designs():
    assert REQUIRED <= set(_names())


def test_every_example_compiles_cleanly(compiled):
    code, report, _ = compiled
    assert code == 0
    assert report["summary"]["errors"] == 0 and report["summary"]["warnings"] == 0
    assert sorted(Path(f["path"]).stem for f in report["files"]) == _names()
    infos = {Path(f["path"]).stem: [d["code"] for d in f["diagnostics"]] for f in report["files"] if f["diagnostics"]}
    assert infos == EXPECTED_INFOS


@pytest.mark.parametrize("name", _names())
def test_the_committed_svg_is_the_fresh_output(compiled, name):
    _, _, out = compiled
    fresh = (out / name / f"{name}_pattern.svg").read_bytes()
    committed = EXAMPLES / f"{name}.svg"
    assert committed.is_file(), f"examples/{name}.svg is missing"
    assert committed.read_bytes() == fresh, f"examples/{name}.svg is stale: refresh it (see this module's doc)"
    assert (out / name / f"{name}_specification.json").is_file()
