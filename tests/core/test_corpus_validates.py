"""Acceptance: `d2gc validate` over GarmentCode's data and the whole reference corpus gives no errors."""

import json


def test_validate_whole_reference_corpus(cli, shared):
    r = cli("validate", "--format", "json", str(shared / "corpus"), str(shared / "garmentcode"))
    report = json.loads(r.out)
    errors = [(f["path"], d["code"]) for f in report["files"] for d in f["diagnostics"] if d["severity"] == "error"]
    assert errors == []
    assert r.code == 0
    kinds = [f["kind"] for f in report["files"]]
    assert kinds.count("design") >= 687 and kinds.count("body") >= 689
