"""A result read back from an archive is the OptimizationResult itself, with the archive's
record added: no field of the live result is declared twice, and it warm-starts a solve
as it is."""

from __future__ import annotations

import dataclasses

import pytest

from mountopt.design import DesignProblem, DesignVariable, OptimizationResult, at_most, solve
from mountopt.io import load_result, save_result
from mountopt.io.archive import SavedResult
from mountopt.metrics import MountMass, StaticSag


def test_a_saved_result_is_an_optimization_result_and_warm_starts_as_it_is(preset, tmp_path):
    prob = DesignProblem(preset, [DesignVariable("mounts.*.D", 0.02, 0.06)], MountMass(),
                         [at_most(StaticSag(), 4e-3)], n_elements=2)
    r = solve(prob, quiet=True)
    saved = load_result(save_result(r, tmp_path / "r.json"))
    assert isinstance(saved, OptimizationResult)
    live = {f.name for f in dataclasses.fields(OptimizationResult)}
    own = set(SavedResult.__annotations__)
    assert not own & live                            # the archive's record only
    assert own == {f.name for f in dataclasses.fields(SavedResult)} - live
    again = solve(saved.problem, quiet=True, warm_start=saved, limits={"static_sag": 4.2e-3})
    ref = solve(prob, quiet=True, limits={"static_sag": 4.2e-3})
    assert again.success and again.options["warm_start_init_point"] == "yes"
    assert again.x["mounts.*.D"] == pytest.approx(ref.x["mounts.*.D"], rel=1e-6)
    plain = saved.to_result()
    assert type(plain) is OptimizationResult and plain.x == saved.x == r.x
