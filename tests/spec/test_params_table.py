"""The parameter table is the one source of truth: check it, and check it against GarmentCode.

Self-consistency always; equality with GarmentCode's default.yaml and a clean read of every
design GarmentCode wrote (its two templates and the 685-case corpus) when ../shared is
present. The corpus checks run on a fixed sample by default and in full with ``-m slow``.
"""

from __future__ import annotations

import json
import math
import random
from functools import lru_cache
from pathlib import Path

import pytest
import yaml

from d2gc.inputs.documents import check_document
from d2gc.inputs.params import BY_PATH, GROUP_PATHS, PARAMS, Kind
from d2gc.inputs.schema import design_schema
from d2gc.inputs.source import load_path
from shared_data import shared_path

SHARED = shared_path()
SAMPLE_SIZE = 30
NUMERIC = (Kind.INT, Kind.FLOAT)


# --- the table on its own ----------------------------------------------------------------

def test_there_are_122_parameters():
    assert len(PARAMS) == 122
    assert len(BY_PATH) == 122, "paths are unique"
    assert not set(BY_PATH) & GROUP_PATHS, "no parameter is also a group"


@pytest.mark.parametrize("param", [p for p in PARAMS if p.kind in NUMERIC], ids=lambda p: p.path)
def test_numeric_range_holds_the_default(param):
    assert param.low is not None and param.high is not None
    assert math.isfinite(param.low) and math.isfinite(param.high)
    assert param.low < param.high
    assert param.low <= param.default <= param.high
    if param.kind is Kind.INT:
        assert all(isinstance(v, int) for v in (param.low, param.high, param.default))


@pytest.mark.parametrize("param", [p for p in PARAMS if p.is_select or p.kind is Kind.BOOL], ids=lambda p: p.path)
def test_options_hold_the_default(param):
    assert param.options, "a select has options"
    assert len(set(param.options)) == len(param.options), "options are distinct"
    assert None not in param.options, "null is not an option; select_null adds it"
    assert param.default in param.allowed
    if param.kind is Kind.SELECT_NULL:
        assert None in param.allowed
    if param.kind is Kind.BOOL:
        assert set(param.options) == {True, False}


@pytest.mark.parametrize("param", PARAMS, ids=lambda p: p.path)
def test_every_parameter_is_described(param):
    assert len(param.description.strip()) >= 20, param.description
    assert param.unit.strip()
    if param.default_prob is not None:
        assert 0 <= param.default_prob <= 1


# --- the table against GarmentCode ---------------------------------------------------------

@lru_cache(maxsize=1)
def _garmentcode_leaves() -> dict[str, dict]:
    data = yaml.safe_load((SHARED / "garmentcode" / "design_params" / "default.yaml").read_text())

    def walk(node: dict, prefix: str):
        for key, value in node.items():
            if isinstance(value, dict) and "v" in value:
                yield prefix + key, value
            else:
                yield from walk(value, prefix + key + ".")

    return dict(walk(data["design"], ""))


def test_table_equals_garmentcode_default(shared):
    leaves = _garmentcode_leaves()
    assert list(leaves) == [p.path for p in PARAMS], "same parameters in GarmentCode's order"
    mismatches = []
    for p in PARAMS:
        leaf = leaves[p.path]
        ours = {"v": p.default, "type": p.kind.value, "range": list(p.gc_range), "default_prob": p.default_prob}
        theirs = {"v": leaf["v"], "type": leaf["type"], "range": leaf["range"], "default_prob": leaf.get("default_prob")}
        if ours != theirs or any(type(a) is bool and type(b) is not bool for a, b in zip(ours["range"], theirs["range"])):
            mismatches.append((p.path, ours, theirs))
    assert not mismatches, "\n".join(f"{path}: ours {o} != GarmentCode {t}" for path, o, t in mismatches)


def test_ranges_and_options_match_garmentcode(shared):
    leaves = _garmentcode_leaves()
    for p in PARAMS:
        gc_range = leaves[p.path]["range"]
        if p.kind in NUMERIC:
            assert (p.low, p.high) == tuple(gc_range), p.path
        elif p.is_select:
            # GarmentCode's range lists the options (null included where it samples none).
            assert set(p.options) == {o for o in gc_range if o is not None}, p.path


# --- every design GarmentCode wrote reads cleanly ------------------------------------------------

@lru_cache(maxsize=1)
def _all_designs() -> tuple[Path, ...]:
    corpus = sorted((SHARED / "corpus").glob("*/*/design.yaml"))
    templates = sorted((SHARED / "garmentcode" / "design_params").glob("*.yaml"))
    return tuple(templates + corpus)


def _sample() -> list[Path]:
    designs = list(_all_designs())
    templates = [p for p in designs if "design_params" in p.parts]
    rest = [p for p in designs if p not in templates]
    return templates + random.Random(20240611).sample(rest, min(SAMPLE_SIZE - len(templates), len(rest)))


def _garmentcode_finds_it_empty(path: Path) -> bool:
    if "design_params" in path.parts:
        return True
    meta = path.parent / "meta.json"
    return meta.is_file() and "Empty pattern" in json.loads(meta.read_text()).get("reason", "")


def _assert_reads_cleanly(path: Path):
    doc, problems = load_path(str(path))
    assert doc is not None, [(d.code, d.message) for d in problems]
    checked = check_document(doc, problems)
    # design-empty is an error, as GarmentCode finds it too for its template (default.yaml, for
    # its sampler) and the sampler's designs it rejected as "Empty pattern"; all else reads cleanly
    errors = [(d.code, d.location.pointer, d.message) for d in checked.diagnostics
              if d.is_error and not (d.code == "design-empty" and _garmentcode_finds_it_empty(path))]
    assert not errors, f"{path}: {errors}"
    assert checked.kind == "design" and checked.design is not None
    assert checked.design.source_format == "garmentcode"
    return checked


def test_corpus_sample_reads_cleanly(shared):
    sample = _sample()
    assert len(sample) == SAMPLE_SIZE
    for path in sample:
        _assert_reads_cleanly(path)


@pytest.mark.slow
def test_whole_corpus_reads_cleanly(shared):
    designs = _all_designs()
    assert len(designs) >= 685
    for path in designs:
        _assert_reads_cleanly(path)


def test_corpus_bodies_read_cleanly(shared):
    from d2gc.inputs.body import read_body
    bodies = sorted((SHARED / "garmentcode" / "bodies").glob("*.yaml"))
    bodies += random.Random(7).sample(sorted((SHARED / "corpus").glob("*/*/body.yaml")), 10)
    for path in bodies:
        doc, problems = load_path(str(path))
        assert doc is not None and not problems
        body, found = read_body(doc)
        assert body is not None and not [d for d in found if d.is_error], (path, [d.message for d in found])


# --- the design schema accepts every corpus design, normalised ----------------------------------

@pytest.fixture(scope="module")
def schema_validator():
    jsonschema = pytest.importorskip("jsonschema")
    schema = design_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def _assert_schema_accepts(validator, path: Path) -> None:
    checked = _assert_reads_cleanly(path)
    for document in (checked.design.to_plain(), checked.design.to_plain(sparse=True)):
        problems = sorted(validator.iter_errors(document), key=lambda e: list(e.absolute_path))
        assert not problems, f"{path}: " + "; ".join(
            f"/{'/'.join(map(str, e.absolute_path))}: {e.message}" for e in problems[:5])


def test_schema_accepts_corpus_sample(shared, schema_validator):
    for path in _sample():
        _assert_schema_accepts(schema_validator, path)


@pytest.mark.slow
def test_schema_accepts_whole_corpus(shared, schema_validator):
    for path in _all_designs():
        _assert_schema_accepts(schema_validator, path)


def test_schema_rejects_what_the_reader_rejects(schema_validator):
    # The schema and the reader agree on the plain format's basic mistakes.
    for bad in ({"design": {"shirt": {"length": 9}}}, {"design": {"sleve": {}}},
                {"design": {"meta": {"upper": "shirt"}}}, {"design": {"collar": {"fc_angle": 95.5}}},
                {"design": {"sleeve": {"sleeveless": "false"}}}):
        assert list(schema_validator.iter_errors(bad)), bad


def test_schema_lists_every_parameter():
    schema = design_schema()

    def leaves(node: dict, prefix: str):
        for name, child in node.get("properties", {}).items():
            if child.get("type") == "object" and "properties" in child:
                yield from leaves(child, prefix + name + ".")
            else:
                yield prefix + name

    assert sorted(leaves(schema["properties"]["design"], "")) == sorted(BY_PATH)
