"""Reading a body takes a plain number within its measurement's range without the checker's
machinery: what it keeps, and every diagnostic, are the checker's."""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from d2gc.inputs import body as body_module
from d2gc.inputs.body import BY_NAME
from d2gc.inputs.source import load_text

_measurement_value = st.one_of(
    st.floats(), st.integers(-10**30, 10**30), st.booleans(), st.none(), st.text(max_size=3),
    st.sampled_from([100, 230, 100 - 1e-9, 230 + 1e-9, 100 - 2e-9, 230 + 2e-9, 99.99999999, 0.0, -0.0]),
    st.floats(90, 240))


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from(sorted(BY_NAME)), _measurement_value, max_size=6))
def test_the_plausible_number_shortcut_says_what_the_check_says(measurements):
    """Measurements read with the shortcut and with every value checked the long way agree, values
    and diagnostics, on numbers in and out of range, at its bounds, and on what is no number."""
    node = {"height": 170.0, **measurements}
    doc, _ = load_text("body:\n  height: 170\n", "b.yaml")

    def read():
        return body_module._read_measurements(doc, node, "/body")

    fast_values, fast_found = read()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(body_module, "_PLAUSIBLE", {})  # no shortcut: every value checked
        slow_values, slow_found = read()
    assert repr(fast_values) == repr(slow_values)
    assert [(d.code, d.message, d.hint) for d in fast_found] == [(d.code, d.message, d.hint) for d in slow_found]
