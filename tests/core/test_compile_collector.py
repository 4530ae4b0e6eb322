"""A compile pauses Python's cyclic garbage collector while it runs and leaves it as it found it:
running or stopped, whether the compile succeeds, reports errors or raises."""

from __future__ import annotations

import gc

import pytest

from d2gc import pipeline
from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design


@pytest.mark.parametrize("enabled", [True, False])
def test_a_compile_pauses_the_collector_and_restores_it(enabled):
    seen = []
    original = pipeline._compile

    def watching(*args):
        seen.append(gc.isenabled())
        return original(*args)

    pipeline._compile, was = watching, gc.isenabled()
    gc.enable() if enabled else gc.disable()
    try:
        result = pipeline.compile_design(default_design().with_values({"meta.bottom": "Pants"}), default_body())
        assert gc.isenabled() is enabled
    finally:
        pipeline._compile = original
        gc.enable() if was else gc.disable()
    assert result.ok and seen == [False]


def test_a_compile_that_raises_still_restores_the_collector(monkeypatch):
    def failing(*args):
        raise RuntimeError("a bug inside the compile")

    monkeypatch.setattr(pipeline, "_compile", failing)
    was = gc.isenabled()
    gc.enable()
    try:
        with pytest.raises(RuntimeError):
            pipeline.compile_design(default_design(), default_body())
        assert gc.isenabled()
    finally:
        gc.enable() if was else gc.disable()
