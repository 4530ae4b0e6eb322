"""The writer of design and body files (d2gc.inputs.block_yaml.dump) writes the bytes of
``yaml.safe_dump(data, **DUMP_OPTIONS)`` for any data, and what it writes in the block layout
itself (:func:`block_yaml.dump_in_layout`), the reader reads back as the same data. Checked on
generated data, GarmentCode's design files, the corpus's design and body files and the
records ``d2gc compile`` writes; and the commands that write design files use it."""

from __future__ import annotations

import io
import math
import random
import sys
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from d2gc.cli.app import run
from d2gc.cli.compile_command import RECORD_DIGITS, design_record
from d2gc.inputs import block_yaml
from d2gc.inputs.body import default_body
from d2gc.inputs.design import Design
from d2gc.inputs.documents import check_text
from d2gc.inputs.source import load_text
from shared_data import shared_path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from fuzz import design_values  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_block_yaml import _typed  # noqa: E402

GARMENTCODE = sorted(shared_path("garmentcode").glob("**/*.yaml")) if shared_path("garmentcode").exists() else []
CORPUS = sorted(shared_path("corpus").glob("*/*/*.yaml")) if shared_path("corpus").exists() else []


def _safe_dump(data) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, default_flow_style=False)


def _read_back(text: str) -> tuple[object, bool]:
    """(the data d2gc reads from ``text``, whether the line reader read it)."""
    calls = []
    original = block_yaml.read_laid_out
    block_yaml.read_laid_out = lambda *args: calls.append(original(*args)) or calls[-1]
    try:
        doc, problems = load_text(text, "design.yaml")
    finally:
        block_yaml.read_laid_out = original
    assert problems == [] and doc is not None
    return doc.data, bool(calls) and calls[-1][0] is not None


def _has_empty_collection(value) -> bool:
    if isinstance(value, (dict, list)):
        items = value.values() if isinstance(value, dict) else value
        return not value or any(_has_empty_collection(item) for item in items)
    return False


def _record(design: Design) -> dict:
    body = default_body()
    return {**design.to_plain(), "body": {k: round(float(v), RECORD_DIGITS) for k, v in body.to_gc()["body"].items()}}


# --- the layout's own lines ---------------------------------------------------------------------

_NAMES = st.from_regex(r"[A-Za-z_][A-Za-z0-9_-]{0,12}", fullmatch=True).filter(
    lambda s: s not in block_yaml._YAML_WORDS)
_LAYOUT_SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-10 ** 20, 10 ** 20),
                            st.floats(allow_nan=False, allow_infinity=False), _NAMES,
                            st.sampled_from(["CircleNeckHalf", "flare-skirt", "x" * 100, "select_null"]))
_LAYOUT_VALUES = st.recursive(
    st.one_of(_LAYOUT_SCALARS, st.lists(_LAYOUT_SCALARS, max_size=5)),
    lambda inner: st.dictionaries(_NAMES, inner, max_size=5), max_leaves=30)
_LAYOUT_RECORDS = st.dictionaries(_NAMES, _LAYOUT_VALUES, min_size=1, max_size=5)


@settings(max_examples=300, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=_LAYOUT_RECORDS)
def test_every_record_in_the_layout_is_written_here_as_safe_dump_and_reads_back_the_same(data):
    text = block_yaml.dump_in_layout(data)
    assert text is not None
    assert text == _safe_dump(data) == block_yaml.dump(data)
    read, by_lines = _read_back(text)
    assert _typed(read) == _typed(data)
    assert by_lines or _has_empty_collection(data)  # `{}` and `[]` are flow: the long way reads them


# --- anything else: PyYAML's bytes --------------------------------------------------------------

_ANY_TEXT = st.one_of(st.text(max_size=40), st.text(alphabet=st.characters(min_codepoint=0x20, max_codepoint=0x7e),
                                                    max_size=140), _NAMES, st.sampled_from(["", "yes", "1.5", "~", "- x"]))
_ANY_SCALARS = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), _ANY_TEXT)
_ANY_KEYS = st.one_of(_ANY_TEXT, st.integers(-5, 5), st.booleans(), st.none())
_ANY_DATA = st.recursive(_ANY_SCALARS, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                               st.dictionaries(_ANY_KEYS, inner, max_size=4)),
                         max_leaves=25)


@settings(max_examples=400, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=_ANY_DATA)
def test_any_data_is_written_as_safe_dump_writes_it(data):
    assert block_yaml.dump(data) == _safe_dump(data)
    text = block_yaml.dump_in_layout(data)
    assert text is None or text == _safe_dump(data)


@pytest.mark.parametrize("scalar", [None, 1, 1.5, True, "x", "two words", ""])
def test_a_document_of_one_scalar_ends_as_pyyaml_ends_it(scalar):
    """PyYAML ends such a document with a ``...`` line (an open-ended scalar); libyaml does not."""
    assert block_yaml.dump(scalar) == _safe_dump(scalar)


def test_the_records_of_many_designs_are_safe_dumps_bytes_written_without_pyyaml(monkeypatch):
    expected = []
    for index in range(300):
        values = design_values(7, index)
        data = _record(Design(values, frozenset(values)))
        expected.append((data, _safe_dump(data)))
    used = []
    original = yaml.dump
    monkeypatch.setattr(yaml, "dump", lambda data, **kw: used.append(kw["Dumper"]) or original(data, **kw))
    for data, text in expected:
        assert block_yaml.dump(data) == text
    assert used == []  # every record is written in the layout


@pytest.mark.parametrize("value", [
    "CircleNeckHalf", "Bezier2NeckHalf", "flare-skirt", "a_b-c", "_x", "x" * 100, "x" * 101, "yes", "No", "ON",
    "off", "null", "NULL", "Null", "y", "n", "true1", "nullable", "onward", "e", "E5", "inf", "nan", "-a", "a:b",
    0.1, 1e-05, 1e-7, 5e-324, 1e16, 1e17, 1.5e300, -0.0, 0.0, 2.0, 123456789.123, -3.25e-9, 1 / 3,
    0, -7, 10 ** 30, True, False, None, {}, [], [1.5, "Skirt2", None, True], float("inf"), float("nan"),
    (1, 2), [[1]], [{"a": 1}], {"nested": {"deeper": {"x": 1}}}, {"": 1}, {1: "int key"},
])
def test_the_layout_writes_safe_dumps_bytes_or_declines(value):
    data = {"design": {"meta": {"upper": value}, "list": [value]}, "body": {"waist": 71.5}, "after": value}
    try:
        expected = _safe_dump(data)
    except yaml.representer.RepresenterError:
        expected = None  # what safe_dump refuses, the layout does not write either, and dump refuses too
        with pytest.raises(yaml.representer.RepresenterError):
            block_yaml.dump(data)
    text = block_yaml.dump_in_layout(data)
    assert text is None or text == expected
    if expected is not None:
        assert block_yaml.dump(data) == expected
    if value in ("CircleNeckHalf", "flare-skirt", "x" * 100) or type(value) is float and math.isfinite(value):
        assert text is not None  # the records' own values are written in the layout


def test_a_mapping_or_list_given_twice_is_left_to_pyyaml_which_writes_an_alias():
    shared = [1, 2]
    data = {"a": shared, "b": shared}
    assert block_yaml.dump_in_layout(data) is None
    assert block_yaml.dump(data) == _safe_dump(data) and "&id001" in block_yaml.dump(data)


@pytest.mark.parametrize("odd", ["caf\u00e9", "\x85", "tab\there", "\r", "line\nbreak", "\u2028", "\x7f"])
def test_strings_beyond_printable_ascii_go_to_pyyaml(odd):
    data = {"design": {"meta": {"upper": odd}}, odd: [odd, 1.5, None, True]}
    assert block_yaml.dump(data) == _safe_dump(data)


def test_random_printable_ascii_strings_give_safe_dumps_bytes():
    rng = random.Random(11)
    alphabet = "".join(chr(c) for c in range(0x20, 0x7F)) + "    "
    for _ in range(2000):
        s = "".join(rng.choice(alphabet) for _ in range(rng.randint(0, 120)))
        data = {"k": s, "n": [s, rng.random() * 10 ** rng.randint(-8, 8), False], s or "e": {"x": rng.randint(-9, 9)}}
        assert block_yaml.dump(data) == _safe_dump(data)


@pytest.mark.parametrize("key", ["", "k" * 122, "k" * 123, "k" * 128, "k" * 129, "two words " * 13])
def test_keys_pyyaml_writes_as_complex_keys_give_safe_dumps_bytes(key):
    data = {"design": {key: 1, "x": [key]}}
    assert block_yaml.dump(data) == _safe_dump(data)


# --- GarmentCode's files, the corpus, the records -----------------------------------------------

def test_garmentcode_design_files_round_trip():
    if not GARMENTCODE:
        pytest.skip("GarmentCode's files are not beside the repository")
    for path in GARMENTCODE:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
        text = block_yaml.dump(data)
        assert text == _safe_dump(data), path
        assert block_yaml.dump_in_layout(data) is not None, path
        read, by_lines = _read_back(text)
        assert _typed(read) == _typed(data) and by_lines, path


def test_the_corpus_design_and_body_files_round_trip():
    if not CORPUS:
        pytest.skip("the corpus is not beside the repository")
    for path in CORPUS:
        data, _ = _read_back(path.read_text(encoding="utf-8"))
        text = block_yaml.dump_in_layout(data)
        assert text is not None and text == _safe_dump(data), path
        read, by_lines = _read_back(text)
        assert _typed(read) == _typed(data) and by_lines, path


def test_the_records_of_corpus_designs_read_back_as_their_design_and_body():
    designs = CORPUS[1::2 * 9]  # design.yaml beside body.yaml: every ninth design, every stratum
    if not designs:
        pytest.skip("the corpus is not beside the repository")
    for path in designs:
        assert path.name == "design.yaml"
        checked = check_text(path.read_text(encoding="utf-8"), str(path), default_body())
        assert checked.design is not None, path
        record = design_record("x", checked.design, checked.compile_body).data.decode("utf-8")
        again = check_text(record, "x_design.yaml")
        assert dict(again.design.values) == dict(checked.design.values), path
        assert again.body.measurements == pytest.approx(checked.compile_body.measurements, abs=10 ** -RECORD_DIGITS)


# --- the commands that write design files ---------------------------------------------------------

def _run(*argv: str) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    code = run(list(argv), out, err)
    return code, out.getvalue()


@pytest.mark.parametrize("options", [(), ("--sparse",), ("--to", "garmentcode")])
def test_normalize_writes_safe_dumps_bytes_of_the_design(tmp_path, options):
    path = tmp_path / "design.yaml"
    path.write_text("design:\n  meta:\n    bottom: PencilSkirt\n    wb: FittedWB\n  pencil-skirt:\n    length: 0.4\n")
    code, text = _run("normalize", str(path), *options)
    assert code == 0
    design = check_text(path.read_text(), str(path)).design
    data = design.to_gc() if "garmentcode" in options else design.to_plain(sparse="--sparse" in options)
    assert text == _safe_dump(data)


def test_the_designer_writes_its_header_then_safe_dumps_bytes():
    from d2gc.agents.designer import design_yaml

    document = {"design": {"meta": {"upper": "Shirt", "bottom": None}, "shirt": {"length": 1.2}}}
    assert design_yaml(document, "a brief\nsecond line") == ("# a brief\n# second line\n" + _safe_dump(document)).encode()


def test_fit_writes_the_fitted_design_with_its_body_as_safe_dump_does(tmp_path):
    from types import SimpleNamespace

    from d2gc.cli.fit_command import _write_outputs

    source = tmp_path / "tight.yaml"
    source.write_text("design:\n  meta:\n    bottom: PencilSkirt\nbody:\n  height: 160\n")
    checked = check_text(source.read_text(), str(source))
    fitted = checked.design.with_values({"pencil-skirt.flare": 0.75})
    result = SimpleNamespace(design=fitted, changes=lambda: {"pencil-skirt.flare": (0.6, 0.75)}, to_dict=lambda: {})
    out = tmp_path / "fitted.yaml"
    args = SimpleNamespace(design=str(source), output=str(out), report=None)
    assert _write_outputs(args, checked, result) == [str(out)]
    data = {**fitted.to_plain(sparse=True), "body": dict(checked.body.to_gc()["body"])}
    assert out.read_text() == "# fitted by d2gc fit: pencil-skirt.flare 0.6 -> 0.75\n" + _safe_dump(data)
