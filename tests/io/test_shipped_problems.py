"""Each shipped problem is defined once, in its problem file; the module builds from it.

``problems/X.py`` reads ``problems/X.toml`` (:func:`mountopt.io.problem_file.
problem_from_file`), so the file and the module cannot disagree; what the module
adds is the resizing of ``make_problem(vehicle, n_elements=, n_frequencies=)``,
checked here against the file's numbers (every other field unchanged).
"""

from __future__ import annotations

import dataclasses

import pytest

from mountopt.cli import problem_module
from mountopt.design import Constraint
from mountopt.io import load_problem_file, problems_equal
from mountopt.metrics import Excursion, OrderForce, OrderReceiver, PeakForce, RideComfort

SHIPPED = ["hf_force", "ride_comfort", "motor_orders", "hf_force_with_pothole", "robust_hf",
           "handlebar_orders", "robust_hf_yield"]


def _metrics(problem):
    return [m for _, m in problem.terms] + [c.metric for c in problem.constraints
                                            if isinstance(c, Constraint)]


@pytest.mark.parametrize("name", SHIPPED)
def test_the_module_builds_its_problem_from_its_file(name):
    mod = problem_module(name)
    assert mod.FILE.name == f"{name}.toml" and mod.FILE.exists()
    assert problems_equal(mod.make_problem(), load_problem_file(mod.FILE).problem)
    a, b = mod.make_problem(), mod.make_problem()      # each call a problem of its own
    assert a is not b and a.cache is not b.cache and problems_equal(a, b)


@pytest.mark.parametrize("name, kind, field", [
    ("hf_force", PeakForce, "n_frequencies"), ("ride_comfort", PeakForce, "n_frequencies"),
    ("motor_orders", OrderForce, "n_speeds"), ("robust_hf", PeakForce, "n_frequencies"),
    ("handlebar_orders", OrderReceiver, "n_speeds")])
def test_make_problem_resizes_only_the_metric_it_names(name, kind, field):
    mod = problem_module(name)
    base, small = mod.make_problem(), mod.make_problem(n_elements=4, n_frequencies=37)
    assert small.n_elements == 4 and base.n_elements == 80
    for a, b in zip(_metrics(base), _metrics(small)):
        if isinstance(a, kind):
            assert getattr(b, field) == 37 and dataclasses.replace(b, **{field: getattr(
                a, field)}) == a
        else:
            assert a == b                       # e.g. the ride comfort keeps its 240
    assert any(isinstance(m, RideComfort) for m in _metrics(small))
    assert small.variables == base.variables and small.scenarios == base.scenarios


def test_the_pothole_problem_puts_one_excursion_on_each_mount_of_the_vehicle(preset):
    from vehicles import perturbed_vehicle

    mod = problem_module("hf_force_with_pothole")
    inclined = perturbed_vehicle(3, third_mount=True).mounts[-1]
    inclined = dataclasses.replace(inclined, material=preset.mounts[0].material)
    five = dataclasses.replace(preset, mounts=(*preset.mounts, inclined))   # four and one
    p = mod.make_problem(five, n_times=50)
    exc = [c.metric for c in p.constraints if isinstance(getattr(c, "metric", None), Excursion)]
    assert len(five.mounts) == 5
    assert [e.mount for e in exc] == [m.name for m in five.mounts]
    assert [e.name for e in exc] == [f"excursion.{m.name}" for m in five.mounts]
    assert all(e.n_times == 50 and e.clearance == 0.008 for e in exc)


def test_the_handlebar_problem_is_the_preset_on_the_beam_frame_with_every_mount_x_free():
    from mountopt.vehicle import paper_2025_beam
    p = problem_module("handlebar_orders").make_problem()
    assert p.vehicle == paper_2025_beam() and p.vehicle.frame.n_modes == 12
    assert isinstance(p.objective, OrderReceiver) and p.objective.point == "handlebar"
    assert [v.name for v in p.variables][6:] == [f"{m}.x" for m in (
        "front_vertical", "rear_vertical", "front_horizontal", "rear_horizontal")]
