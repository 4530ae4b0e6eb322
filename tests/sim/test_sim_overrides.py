"""The benchmarks' --set FIELD=VALUE overrides of SimOptions."""

from dataclasses import replace

import pytest

from d2gc.sim.solver import SimOptions, parse_sim_overrides


def test_each_value_is_read_as_its_fields_type():
    got = parse_sim_overrides(["self_contact=false", "damping=0.1", "iterations=8", "solver=xpbd"])
    assert got == {"self_contact": False, "damping": 0.1, "iterations": 8, "solver": "xpbd"}
    assert replace(SimOptions(), **got).iterations == 8


def test_an_unknown_field_is_named():
    with pytest.raises(ValueError, match="no field 'nope'"):
        parse_sim_overrides(["nope=1"])


def test_substeps_follow_the_resolution():
    # SimOptions.substeps = 0: the time step in proportion to the edge length, even, at least 6
    from d2gc.sim.solver import substeps_for

    assert [substeps_for(h) for h in (4.0, 3.0, 2.0, 1.5, 1.0, 0.5)] == [6, 6, 10, 12, 18, 36]
    assert SimOptions().substeps == 0


def test_seam_stiffness_follows_the_resolution():
    # SimOptions.seam_ke = 0: 2e3 N/m at 3 cm and coarser (the CI drapes), 1e4 at 1 cm and finer
    from d2gc.sim.solver import seam_ke_for

    got = [seam_ke_for(h) for h in (4.0, 3.0, 2.0, 1.5, 1.0, 0.5)]
    assert got == pytest.approx([2.0e3, 2.0e3, 4.0e3, 6.0e3, 1.0e4, 1.0e4])
    assert SimOptions().seam_ke == 0.0


def test_fields_by_resolution_are_filled_and_set_ones_kept():
    from d2gc.sim.solver import for_resolution

    filled = for_resolution(SimOptions(), 1.0)
    assert (filled.substeps, filled.seam_ke) == (18, 1.0e4)
    kept = for_resolution(SimOptions(substeps=4, seam_ke=5.0e3), 1.0)
    assert (kept.substeps, kept.seam_ke) == (4, 5.0e3)
