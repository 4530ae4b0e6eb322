"""A diagnostic's ctx is frozen all the way down (mappings read-only, lists as tuples), its plain
values kept as they are, and it thaws back to the data it was made from."""

from __future__ import annotations

from collections import OrderedDict
from types import MappingProxyType

import pytest

from d2gc.diagnostics import Location, make


class _Text(str):
    pass


def _made(**ctx):
    return make("geometry-error", "the edge is too short", Location(file="skirt.d2g", line=3), **ctx)


def test_nested_values_are_frozen_and_plain_ones_kept():
    label = _Text("front")
    diagnostic = _made(value=1.5, count=3, flag=True, none=None, name=label,
                       lengths=[1.0, [2.0, {"k": [3]}]], side=OrderedDict(panel="front", edge=2), pair=(1, [2]))
    ctx = diagnostic.ctx
    assert isinstance(ctx, MappingProxyType)
    assert ctx["value"] == 1.5 and ctx["count"] == 3 and ctx["flag"] is True and ctx["none"] is None
    assert ctx["name"] is label  # a str subclass is a plain value too
    assert ctx["lengths"] == (1.0, (2.0, MappingProxyType({"k": (3,)})))
    assert isinstance(ctx["lengths"][1][1], MappingProxyType)
    assert isinstance(ctx["side"], MappingProxyType) and dict(ctx["side"]) == {"panel": "front", "edge": 2}
    assert ctx["pair"] == (1, [2])  # a tuple is kept as given
    with pytest.raises(TypeError):
        ctx["lengths"][1][1]["k"] = 4


def test_the_json_form_gives_back_the_data():
    diagnostic = _made(lengths=[1.0, [2.0, {"k": [3]}]], params=["skirt.length"])
    ctx = diagnostic.to_json()["ctx"]
    assert ctx["lengths"] == [1.0, [2.0, {"k": [3]}]] and ctx["params"] == ["skirt.length"]
