"""Properties of reading designs and bodies, over the Hypothesis strategies of d2gc.inputs.strategies.

Valid designs validate without errors and survive a round trip through either format as
YAML or JSON text; broken designs never crash, report only registered codes, and report an
error at the place that was broken.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from d2gc.diagnostics.codes import registry
from d2gc.inputs import strategies
from d2gc.inputs.body import MEASUREMENTS, read_body
from d2gc.inputs.design import Design
from d2gc.inputs.documents import check_document
from d2gc.inputs.params import PARAMS
from d2gc.inputs.source import load_text

FAST = settings(max_examples=40, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def dump(document: dict, as_json: bool) -> str:
    if as_json:
        return json.dumps(document, indent=1)
    return yaml.safe_dump(document, sort_keys=False, allow_unicode=True)


def check_text(text: str, as_json: bool):
    doc, problems = load_text(text, "design.json" if as_json else "design.yaml")
    assert doc is not None, [p.message for p in problems]
    return check_document(doc, problems)


def errors(checked) -> list:
    return [d for d in checked.diagnostics if d.is_error]


def same_values(a: Design, b: Design) -> bool:
    # Equal values, and a bool never read back as a number (True == 1 in Python).
    return all(a[p.path] == b[p.path] and isinstance(a[p.path], bool) == isinstance(b[p.path], bool)
               for p in PARAMS)


# --- valid designs -----------------------------------------------------------------------

@FAST
@given(strategies.designs(), st.booleans())
def test_valid_documents_have_no_errors(document, as_json):
    checked = check_text(dump(document, as_json), as_json)
    assert checked.kind == "design"
    assert not errors(checked), [(d.code, d.message) for d in errors(checked)]
    assert all(d.code in registry() for d in checked.diagnostics)


@FAST
@given(strategies.design_objects(), st.sampled_from(("plain", "garmentcode", "sparse")), st.booleans())
def test_round_trip_through_text(design, fmt, as_json):
    document = design.to_gc() if fmt == "garmentcode" else design.to_plain(sparse=fmt == "sparse")
    checked = check_text(dump(document, as_json), as_json)
    assert not errors(checked), [(d.code, d.message) for d in errors(checked)]
    back = checked.design
    assert back is not None
    assert same_values(design, back)
    assert back.source_format == ("garmentcode" if fmt == "garmentcode" else "plain")
    # And once more from what was read: normalising is idempotent.
    assert back.to_plain() == design.to_plain()
    assert back.to_gc() == design.to_gc()


def test_every_option_and_end_is_reachable():
    # The strategy must be able to draw every select option and both ends of every range.
    for p in PARAMS:
        seen: set = set()

        @settings(max_examples=6, deadline=None, database=None, derandomize=True,
                  suppress_health_check=list(HealthCheck))
        @given(st.lists(strategies.param_values(p), min_size=10, max_size=10))
        def collect(values):
            seen.update(values)

        collect()
        if p.is_select or p.kind.value == "bool":
            assert seen == set(p.allowed), p.path
        else:
            assert {p.low, p.high, p.default} <= seen, p.path
            assert seen - {p.low, p.high, p.default}, f"{p.path}: nothing drawn inside the range"


# --- bodies ------------------------------------------------------------------------------

@FAST
@given(strategies.body_documents(), st.booleans())
def test_valid_bodies_read_cleanly(document, as_json):
    text = dump(document, as_json)
    doc, problems = load_text(text, "body.json" if as_json else "body.yaml")
    assert doc is not None and not problems
    body, found = read_body(doc)
    assert body is not None, [(d.code, d.message) for d in found]
    assert not [d for d in found if d.is_error]
    assert body["_leg_length"] > 20
    assert all(body[m.name] == pytest.approx(document["body"][m.name]) for m in MEASUREMENTS)


@FAST
@given(strategies.designs("sparse"), strategies.body_documents())
def test_design_with_embedded_body(document, body_doc):
    combined = {**document, **body_doc}
    checked = check_text(dump(combined, False), False)
    assert not errors(checked), [(d.code, d.message) for d in errors(checked)]
    assert checked.body is not None


def test_garmentcode_bodies_are_in_the_strategy():
    assert set(strategies.GARMENTCODE_BODIES) == {"mean_all", "mean_female", "mean_male"}
    for values in strategies.GARMENTCODE_BODIES.values():
        assert set(values) == {m.name for m in MEASUREMENTS}


def test_embedded_bodies_match_garmentcode(shared):
    for name, values in strategies.GARMENTCODE_BODIES.items():
        reference = yaml.safe_load((shared / "garmentcode" / "bodies" / f"{name}.yaml").read_text())["body"]
        assert dict(values) == pytest.approx(reference), name


# --- broken designs ----------------------------------------------------------------------

def assert_reported_at_the_break(broken, as_json: bool) -> None:
    checked = check_text(dump(broken.document, as_json), as_json)
    table = registry()
    assert all(d.code in table for d in checked.diagnostics)
    assert not checked.ok
    at_place = [d for d in errors(checked) if d.location.pointer == broken.pointer]
    assert at_place, (broken.mutation, broken.pointer, [(d.code, d.location.pointer) for d in checked.diagnostics])
    assert {d.code for d in at_place} & set(broken.codes), (broken.mutation, [d.code for d in at_place])
    for d in at_place:
        assert d.hint, d.code
        assert d.location.line is not None, (d.code, d.location)


@settings(max_examples=50, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(strategies.broken_designs(), st.booleans())
def test_broken_designs_are_reported_where_they_break(broken, as_json):
    assert_reported_at_the_break(broken, as_json)


@pytest.mark.parametrize("mutation", strategies.MUTATIONS)
def test_each_kind_of_mistake(mutation):
    @settings(max_examples=6, deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(strategies.broken_designs(mutation=mutation), st.booleans())
    def check(broken, as_json):
        assert broken.mutation == mutation
        assert_reported_at_the_break(broken, as_json)

    check()


@settings(max_examples=40, deadline=None, database=None)
@given(st.binary(max_size=300) | st.text(max_size=300))
def test_arbitrary_input_never_crashes(data):
    from d2gc.inputs.source import load_bytes
    raw = data if isinstance(data, bytes) else data.encode("utf-8")
    doc, problems = load_bytes(raw, "fuzz.yaml")
    if doc is not None:
        problems = list(check_document(doc, problems).diagnostics)
    assert all(p.code in registry() for p in problems)


def test_importing_d2gc_does_not_need_hypothesis():
    code = ("import sys; sys.modules['hypothesis'] = None; "
            "import d2gc.inputs.strategies, d2gc.inputs.documents, d2gc.cli; print('ok')")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0 and result.stdout.strip() == "ok", result.stderr


@pytest.mark.slow
@settings(max_examples=1500, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(strategies.broken_designs(), st.booleans())
def test_broken_designs_long_run(broken, as_json):
    assert_reported_at_the_break(broken, as_json)
