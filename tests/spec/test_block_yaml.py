"""The line reader of design and body files (d2gc.inputs.block_yaml) reads what the composer and
builder read, identically: the same data (types, key order), the same diagnostics (none, for
what it reads: anything with something to report goes the long way), the same place for every
value and key. Compared on GarmentCode's files, the corpus, every YAML file of the repository,
mutations of them and generated YAML."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from d2gc.inputs import block_yaml, source
from d2gc.inputs.design import default_design
from d2gc.inputs.source import load_text
from shared_data import shared_path

REPO = Path(__file__).resolve().parents[2]
SEED_FILES = sorted(REPO.glob("examples/**/*.yaml")) + sorted(REPO.glob("tests/**/*.yaml"))
GARMENTCODE = sorted(shared_path("garmentcode").glob("**/*.yaml")) if shared_path("garmentcode").exists() else []


def _read_long(text: str, path: str):
    original = block_yaml.read_laid_out
    block_yaml.read_laid_out = lambda *args: (None, None)
    try:
        return load_text(text, path)
    finally:
        block_yaml.read_laid_out = original


def _typed(value):
    """``value`` with every scalar's type and exact value (a float's sign and NaN included,
    integers of any length), and every mapping's key order."""
    if isinstance(value, dict):
        return ("map", [(key, _typed(item)) for key, item in value.items()])
    if isinstance(value, list):
        return ("seq", [_typed(item) for item in value])
    if isinstance(value, float):
        return ("float", value.hex())
    if isinstance(value, int) and not isinstance(value, bool):
        return ("int", hex(value))
    return (type(value).__name__, value)


def _spans(doc) -> dict:
    if doc is None:
        return {}
    out = {}
    for key in (False, True):
        spans = doc.key_spans if key else doc.value_spans
        for pointer in spans:
            location = doc.location(pointer, key=key)
            out[pointer, key] = (location.line, location.column, location.end_line, location.end_column)
    return out


def same_both_ways(text: str, path: str = "design.yaml") -> bool:
    """The line reader's reading of ``text`` equals the long way's; True when it read it."""
    fast, fast_problems = load_text(text, path)
    slow, slow_problems = _read_long(text, path)
    assert [d.to_json() for d in fast_problems] == [d.to_json() for d in slow_problems]
    assert (fast is None) == (slow is None)
    if fast is None:
        return False
    assert _typed(fast.data) == _typed(slow.data)
    read_here = isinstance(fast.value_spans, source.NodeSpans) and isinstance(fast.value_spans._graph, source.BlockGraph)
    if read_here:
        assert _spans(fast) == _spans(slow)  # scalars placed from the text, the rest from the graph
        for pointer in ("/nothing", "/design/nothing/v", "design", "/design/0", "/body/x/y/z"):
            assert fast.location(pointer) == slow.location(pointer)
            assert fast.location(pointer, key=True) == slow.location(pointer, key=True)
    return read_here


def _design_text() -> str:
    return yaml.safe_dump(default_design().to_gc(), sort_keys=False)


def test_garmentcode_files_are_read_here_and_the_same():
    if not GARMENTCODE:
        pytest.skip("GarmentCode's files are not beside the repository")
    for path in GARMENTCODE:
        assert same_both_ways(path.read_text(), path.name), path


def test_every_yaml_file_of_the_repository_reads_the_same():
    read_here = [same_both_ways(path.read_text(encoding="utf-8", errors="replace"), path.name) for path in SEED_FILES]
    assert any(read_here)


def test_the_corpus_design_and_body_files_read_the_same():
    corpus = shared_path("corpus")
    if not corpus.exists():
        pytest.skip("the corpus is not beside the repository")
    files = sorted(corpus.glob("*/*/*.yaml"))
    assert files
    for path in files[::7]:  # a seventh of the corpus, every stratum (bench/ compares all of it)
        assert same_both_ways(path.read_text(), path.name), path


#: values that YAML 1.1 (as the builder reads it) and the line reader must agree on, or leave
SCALARS = [
    "1e3", "1E-3", ".5", "-.5", "+.5", "5.", "1.0e+3", "-.inf", ".Inf", "+.INF", ".nan", ".NaN", "NaN", "inf",
    "0x1F", "0o17", "0b101", "017", "08", "-0", "+0", "0", "1_000", "1__0", "_1", "1:30", "-1:30:00", "190:20:30.15",
    "2001-12-14", "2001-12-14t21:59:43.10-05:00", "yes", "No", "ON", "off", "y", "n", "Y", "True", "FALSE",
    "~", "null", "Null", "NULL", "nUll", "", "=", "<<", "a b", "a  b", "a #b", "a#b", "a: b", "a:b", "- x", "-",
    "--", "---", "...", "-a", "+", ".", "..", "'x'", "''", "'it''s'", '"y"', '""', '"a\\"b"', '"a#b"', "'a: b'",
    "'a", '"b', "&a x", "*a", "!!str 1", "!!int 3", "!x y", "[1, 2]", "{a: 1}", "|", ">", "@x", "`x", "%x",
    "?", "? x", ": x", "é", "x\t", "\tx", "a\x01b", "'\x7f'", '"\x0b"', "x # \x1f", "x\u2028y", "x\x85", "9" * 4400, "1." + "9" * 5000, "0x" + "f" * 5000, "v" * 1100,
]
KEYS = ["v", "null", "true", "Yes", "1", "1.5", "a b", "'q'", '"q"', "-k", "k-", "k.k", "_k", "~", "<<", "?k",
        "k" * 1030, "x:y", "=", "é"]


def _mutations(text: str, rng: random.Random) -> str:
    lines = text.split("\n")
    at = rng.randrange(len(lines))
    line = lines[at]
    indent = len(line) - len(line.lstrip(" "))
    kind = rng.randrange(14)
    if kind == 0 and ":" in line:
        lines[at] = line.split(":", 1)[0] + ": " + rng.choice(SCALARS)
    elif kind == 1 and line.lstrip().startswith("- "):
        lines[at] = " " * indent + "- " + rng.choice(SCALARS)
    elif kind == 2:
        lines[at] = " " * max(0, indent + rng.choice((-3, -2, -1, 1, 2, 3))) + line.lstrip(" ")
    elif kind == 3:
        lines.insert(at, line)  # a repeated key or entry
    elif kind == 4:
        lines.insert(at, " " * rng.randrange(8) + rng.choice(("# note", "#", "", "   ", "  # a: b", "#- x")))
    elif kind == 5:
        lines[at] = line + rng.choice((" # c", "  #c", "#c", "   ", " ", ":", " :", " - x", " &a", "\t"))
    elif kind == 6 and ":" in line:
        lines[at] = " " * indent + rng.choice(KEYS) + ":" + line.split(":", 1)[1]
    elif kind == 7:
        lines.insert(at + 1, " " * (indent + rng.choice((1, 2, 4))) + rng.choice(("more", "k: 1", "- 1", "# c")))
    elif kind == 8:
        return rng.choice(("---\n", "%YAML 1.1\n---\n", "# top\n", "\n", " ", "\ufeff")) + text
    elif kind == 9:
        return text + rng.choice(("...\n", "---\n", "x", "\n\n\n", "  ", "# end", "- y\n", "k: [\n"))
    elif kind == 10:
        return text.replace("\n", rng.choice(("\r\n", "\r", "\n\n")))
    elif kind == 11:
        return text.rstrip("\n")
    elif kind == 12 and line.strip():
        lines[at] = line.replace(" ", "\t", 1)
    elif kind == 13 and line.rstrip().endswith(":"):
        lines.insert(at + 1, " " * indent + "- " + rng.choice(SCALARS))  # an entry at the key's own indent
    return "\n".join(lines)


def _mutation_bases() -> list[str]:
    bases = [_design_text(), yaml.safe_dump({"body": {"height": 170.5, "waist": 80, "bust": 95.25}}, sort_keys=False)]
    bases += [path.read_text() for path in GARMENTCODE[:3]]
    return bases


def test_mutated_design_and_body_files_read_the_same():
    rng = random.Random(25)
    read_here = 0
    for base in _mutation_bases():
        for _ in range(120):
            text = base
            for _ in range(rng.randrange(1, 4)):
                text = _mutations(text, rng)
            read_here += same_both_ways(text, rng.choice(("design.yaml", "body.yaml")))
    assert read_here > 50  # many mutations keep the layout; the rest went the long way


@pytest.mark.parametrize("value", SCALARS)
def test_every_scalar_as_a_value_and_an_entry_reads_the_same(value):
    same_both_ways(f"design:\n  pants:\n    length:\n      v: {value}\n      range:\n      - {value}\n")
    same_both_ways(f"design:\n  pants:\n    length: {value}  # c\n")


@pytest.mark.parametrize("key", KEYS)
def test_every_key_reads_the_same(key):
    same_both_ways(f"design:\n  {key}:\n    v: 1\n  {key}x: 2\n")


_WORDS = st.sampled_from(["a", "b", "v", "range", "k-1", "x.y", "null", "yes", "1"])
_VALUES = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True),
                    st.text(alphabet="ab #:-'\".~_019eE+", max_size=8))
_TREES = st.recursive(_VALUES, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(_WORDS, inner, max_size=4)), max_leaves=25)


@settings(max_examples=150, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(tree=st.dictionaries(_WORDS, _TREES, min_size=1, max_size=5), flow=st.booleans(),
       indent=st.sampled_from([2, 3, 4]))
def test_generated_yaml_reads_the_same(tree, flow, indent):
    text = yaml.safe_dump(tree, sort_keys=False, default_flow_style=None if flow else False, indent=indent)
    same_both_ways(text)


def test_a_design_is_read_here_and_a_value_placed_without_composing(monkeypatch):
    composed = []
    original = yaml.compose
    monkeypatch.setattr(yaml, "compose", lambda *a, **k: composed.append(1) or original(*a, **k))
    text = _design_text()
    doc, problems = load_text(text, "design.yaml")
    assert problems == [] and isinstance(doc.value_spans._graph, source.BlockGraph)
    lines = text.splitlines()
    row = next(i for i, line in enumerate(lines) if line.strip() == "waistband:")
    row = next(i for i in range(row, len(lines)) if lines[i].strip() == "width:")
    location = doc.location("/design/waistband/width/v")
    assert (location.line, location.column) == (row + 2, lines[row + 1].index("v:") + 4)
    assert doc.location("/design/waistband/width/range/1").line == row + 5
    assert doc.location("/design/waistband/width", key=True).line == row + 1
    assert composed == []
    doc.location("/design/waistband")  # a mapping's place: the graph is composed for it
    assert composed == [1]


def test_each_reading_has_its_own_mappings_and_lists():
    text = _design_text()
    first, _ = load_text(text, "design.yaml")
    first.data["design"]["waistband"]["width"]["range"].append("changed")
    first.data["design"]["meta"].clear()
    again, _ = load_text(text, "design.yaml")  # every line of it seen before
    assert again.data == yaml.safe_load(text) and isinstance(again.value_spans._graph, source.BlockGraph)


# --- plans: the designs of one template read from their v: values --------------------------

def _with_values(text: str, values) -> str:
    """``text`` with whatever follows each ``v: `` replaced by the next of ``values`` (in turn)."""
    values = iter(values)
    return block_yaml._SLOT.sub(lambda found: "v: " + next(values), text)


def _plan_of(text: str):
    around = "\x00".join(block_yaml._SLOT.split(text)[::2])
    return block_yaml._PLANS.get(source._block_scalar, {}).get(around)


def _planned_three_times(text: str, values) -> None:
    """``text`` read the same both ways with its own values, then again (its template planned),
    then with each of ``values`` in every v: line, turn by turn, through the plan where it reads them."""
    slots = len(block_yaml._SLOT.findall(text))
    for turn, value in enumerate(["", ""] + list(values)):
        given = text if turn < 2 else _with_values(text, (value if i % 3 == turn % 3 else "0.5" for i in range(slots)))
        same_both_ways(given)


def test_a_template_is_planned_on_its_second_reading_and_then_read_from_its_values(monkeypatch):
    text = _design_text()
    slots = len(block_yaml._SLOT.findall(text))
    assert slots > 50
    assert same_both_ways(text) and same_both_ways(text)
    assert type(_plan_of(text)) is block_yaml._Plan
    lines = []
    monkeypatch.setattr(block_yaml, "_structure", lambda *args, **kw: lines.append(1) or None)
    values = ["0.25", "-3", "'quoted'", '"dq"', "null", "true", "x  # a comment", "1e3", "Skirt2", "~"]
    for value in values:
        given = _with_values(text, [value] * slots)
        doc, problems = load_text(given, "design.yaml")
        assert problems == [] and isinstance(doc.value_spans._graph, source.BlockGraph)
        monkeypatch.undo()
        same_both_ways(given)
        monkeypatch.setattr(block_yaml, "_structure", lambda *args, **kw: lines.append(1) or None)
    assert lines == []  # every one read from its values, none line by line


@pytest.mark.parametrize("value", SCALARS + ["1 ", "1\t", "1\r", "", " 1", "# c", "1 #c", "1#c", "'a'b", "x\x00"])
def test_every_scalar_as_a_planned_value_reads_the_same(value):
    """A value the plan does not read (a comment where the value would be, a tab, a flow
    collection, a scalar the builder reports) goes the line loop's way, which reads it or leaves it."""
    _planned_three_times(_design_text(), [value, value + "  # c"])
    for path in GARMENTCODE[:1]:
        _planned_three_times(path.read_text(), [value])


def test_a_text_with_a_cut_of_its_own_is_not_read_by_the_plan():
    planned = "design:\n  a:\n    v: 1\n  b:\n    v: 2\n  c: x\n"
    for _ in range(3):
        assert same_both_ways(planned)
    assert type(_plan_of(planned)) is block_yaml._Plan
    # the same text around one v: value fewer, where the other was: a NUL, read neither way
    assert not same_both_ways("design:\n  a:\n    \x00\n  b:\n    v: 2\n  c: x\n")


@pytest.mark.parametrize("text", [
    "design:\n  a:\n    xv: 1\n    v: 2\n",                 # "v: " after a key's other letters
    "design:\n  a:\n    k: 'v: 1'\n    v: 2\n",             # inside a quoted value
    "design:\n  a:\n    k: 1 # v: 1\n    v: 2\n",           # inside a comment
    "design:\n  a:\n    v: 1\n  d2gc_value_0: 3\n",         # the placeholder's own text
    "design:\n  a:\n    v: 1\n  b: d2gc_value_0\n",
    "design:\n  - v: 1\n  - v: 2\n",                          # a mapping in a sequence
    "design:\n  a:\n    v: 1\n    v: 2\n",                  # a key twice
    "v: 1\n",                                               # a value at the top
])
def test_texts_with_v_lines_a_plan_does_not_read_read_the_same(text):
    _planned_three_times(text, ["2", "'s'", "3 # c", "[1]", "yes"])


_ODD_VALUES = st.one_of(st.sampled_from(SCALARS), st.text(alphabet="ab #:-'\".~_019eE+\t\r\x00[]{}&*!|>%@`?,", max_size=8))


@settings(max_examples=150, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(seed=st.integers(0, 2**32), mutations=st.integers(0, 3), values=st.lists(_ODD_VALUES, min_size=1, max_size=4))
def test_generated_templates_and_values_read_the_same(seed, mutations, values):
    """A template (a design, maybe with odd spacing, comments, quotes, CRLF, tabs, repeated keys
    or entries), planned, then read with odd values in its v: lines."""
    rng = random.Random(seed)
    text = rng.choice(_PLAN_BASES)
    for _ in range(mutations):
        text = _mutations(text, rng)
    _planned_three_times(text, values)


_PLAN_BASES = [_design_text(), yaml.safe_dump({"design": {"a": {"v": 1, "range": [0, 2]}, "b": {"v": "x"}}},
                                               sort_keys=False, indent=4)]


def test_each_reading_through_a_plan_has_its_own_mappings_and_lists():
    text = _design_text()
    for _ in range(2):
        load_text(text, "design.yaml")
    first, _ = load_text(text, "design.yaml")
    first.data["design"]["waistband"]["width"]["range"].append("changed")
    first.data["design"]["meta"].clear()
    again, _ = load_text(text, "design.yaml")
    assert again.data == yaml.safe_load(text)


def test_a_plan_outlives_a_stream_of_templates_met_once(monkeypatch):
    # from no plans: the plans the tests before made (half the room or more) would all go at once
    monkeypatch.setitem(block_yaml._PLANS, source._block_scalar, {})
    text = _design_text()
    for _ in range(2):
        load_text(text, "design.yaml")
    for number in range(3 * block_yaml._PLANS_MAX):
        once = f"design:\n  k{number}:\n    v: {number}\n"
        doc, _ = load_text(once, "design.yaml")
        assert doc.data == {"design": {f"k{number}": {"v": number}}}
    assert type(_plan_of(text)) is block_yaml._Plan
    assert len(block_yaml._PLANS[source._block_scalar]) <= block_yaml._PLANS_MAX


def test_threads_reading_streams_of_templates_met_once_share_the_plans_safely():
    """d2gc is a library: threads reading designs at once share the module's plans. Room made
    for more templates while another thread adds one must not fail the read ("dictionary
    changed size during iteration", a KeyError). Thread switches are made as
    frequent as the interpreter allows, so that the threads interleave within the clearing."""
    import sys
    import threading

    failures: list[str] = []

    def read_templates(thread: int) -> None:
        try:
            for number in range(3000):
                text = f"design:\n  k{thread}_{number}:\n    v: {number}\n  other:\n    v: 1\n"
                doc, problems = load_text(text, "design.yaml")
                assert problems == [] and doc.data["design"][f"k{thread}_{number}"] == {"v": number}
        except Exception as error:  # noqa: BLE001 - any failure of a thread is the finding
            failures.append(repr(error))

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        for _ in range(4):
            threads = [threading.Thread(target=read_templates, args=(thread,)) for thread in range(6)]
            for thread in threads:
                thread.start()
            for thread in threads:
                thread.join()
    finally:
        sys.setswitchinterval(interval)
    assert failures == []
