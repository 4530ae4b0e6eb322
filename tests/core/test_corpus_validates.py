"""Acceptance: `d2gc validate` over GarmentCode's data and the whole reference corpus gives no errors
but design-empty, on the designs GarmentCode itself finds empty."""

import json
from pathlib import Path


def test_validate_whole_reference_corpus(cli, shared):
    r = cli("validate", "--format", "json", str(shared / "corpus"), str(shared / "garmentcode"))
    report = json.loads(r.out)
    errors = [(f["path"], d["code"]) for f in report["files"] for d in f["diagnostics"] if d["severity"] == "error"
              and not (d["code"] == "design-empty" and _garmentcode_finds_it_empty(Path(f["path"])))]
    assert errors == []
    assert r.code == 1  # the empty designs: GarmentCode's template and the sampler's rejects
    kinds = [f["kind"] for f in report["files"]]
    assert kinds.count("design") >= 687 and kinds.count("body") >= 689


def _garmentcode_finds_it_empty(design: Path) -> bool:
    """design-empty is an error everywhere; GarmentCode agrees for its template (default.yaml, no
    garment) and for the sampler's designs it rejected as "Empty pattern" (their meta.json)."""
    if "design_params" in design.parts:
        return True
    meta = design.parent / "meta.json"
    return meta.is_file() and "Empty pattern" in json.loads(meta.read_text()).get("reason", "")
