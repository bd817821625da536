"""The explorer's logic without a browser: controls -> vehicle -> the numbers shown.

References: the vehicle's fields as the design variable defines them (ties, shifts), a
model built afresh from the explored vehicle (not the explorer's own models), the metrics'
own numeric paths, :func:`solve` from the same start, and the vehicle file reader.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mountopt.design import DesignProblem, DesignVariable, at_most, solve
from mountopt.errors import ParameterError
from mountopt.explorer.progress import IpoptProgress, parse_iterations
from mountopt.explorer.state import ExplorerState
from mountopt.io.vehicle_file import load_vehicle
from mountopt.metrics import PeakForce, RideComfort, StaticSag
from mountopt.modal.mount_system import mode_frequencies
from mountopt.physics.model import PlanarModel
from mountopt.vehicle.parameter_vector import flatten

pytest.importorskip("ipywidgets")


@pytest.fixture(scope="module")
def state():
    return ExplorerState()


def _flat(vehicle):
    names, vec = flatten(vehicle)
    return dict(zip(names, vec))


def test_a_slider_drives_the_fields_its_variable_names(state):
    before = _flat(state.vehicle())
    state.set("D_vertical", 0.052)
    state.set("front_vertical.x", 0.31)
    after = _flat(state.vehicle())
    try:
        # a tie: front and rear vertical mounts share D; nothing else moves
        assert after["mounts.front_vertical.D"] == 0.052
        assert after["mounts.rear_vertical.D"] == 0.052
        # a position: the powertrain point is the variable, the frame point shifts with it
        shift = 0.31 - before["mounts.front_vertical.on_powertrain.x"]
        assert after["mounts.front_vertical.on_powertrain.x"] == 0.31
        assert after["mounts.front_vertical.on_frame.x"] == pytest.approx(
            before["mounts.front_vertical.on_frame.x"] + shift, abs=1e-15)
        moved = {k for k in after if after[k] != before[k]}
        assert moved == {"mounts.front_vertical.D", "mounts.rear_vertical.D",
                         "mounts.front_vertical.on_powertrain.x",
                         "mounts.front_vertical.on_frame.x"}
    finally:
        state.set("D_vertical", 0.04)
        state.set("front_vertical.x", before["mounts.front_vertical.on_powertrain.x"])


def test_the_numbers_shown_are_those_of_a_model_of_the_explored_vehicle(state):
    state.set("E0", 8e6)
    state.set("speed", 27.0)
    try:
        snap = state.snapshot()
        vehicle = state.vehicle()
        f = PeakForce().grid
        for mm in ("spring", "chain", "rod"):
            fresh = PlanarModel(vehicle, mount_model=mm, n_elements=80)   # built anew
            ft = fresh.frequency_response(f, 27.0, "powertrain_fy").transmitted_force_norm
            np.testing.assert_allclose(snap.force[mm], ft, rtol=1e-10)
        chain = PlanarModel(vehicle, mount_model="chain", n_elements=80)
        assert snap.objective == pytest.approx(PeakForce().numeric(chain, chain.p0), rel=1e-10)
        assert snap.comfort == pytest.approx(
            RideComfort(road="average", speeds=27.0).numeric(chain, chain.p0), rel=1e-10)
        assert snap.sag == pytest.approx(StaticSag().numeric(chain, chain.p0), rel=1e-12)
        np.testing.assert_allclose(snap.modes, mode_frequencies(chain, chain.p0, "storage"),
                                   rtol=1e-10)
        # every constraint row as the constraint itself reports it
        base = [c.baseline(chain, state.problem.p0) for c in state.problem.constraints]
        expected = [e for c, b in zip(state.problem.constraints, base)
                    for e in c.report(chain, chain.p0, b)]
        assert [e.name for e in snap.constraints] == [e.name for e in expected]
        for got, want in zip(snap.constraints, expected):
            assert got.unit == want.unit
            for side in ("lower", "upper"):
                g, w = getattr(got, side), getattr(want, side)
                assert (g is None and w is None) or g == pytest.approx(w, rel=1e-12)
            assert got.value == pytest.approx(want.value, rel=1e-10)
    finally:
        state.set("E0", 5.5e6)
        state.set("speed", 20.0)


def test_the_page_shows_those_numbers(state):
    from mountopt.explorer.app import format_value, numbers_html
    snap = state.snapshot()
    page = numbers_html(snap)
    assert f"data-name='static_sag'>{format_value(snap.sag * 1e3)}</span>" in page
    assert f"data-name='comfort'>{format_value(snap.comfort)}</span>" in page
    assert snap.comfort_label in page


def test_a_violated_constraint_is_shown_as_such(state):
    from mountopt.explorer.app import numbers_html
    assert state.snapshot().violated == []            # the preset meets hf_force's limits
    state.set("D_vertical", 0.062)                    # stiffer: the highest mode leaves 14 Hz
    try:
        snap = state.snapshot()
        names = [c.name for c in snap.violated]
        assert len(names) == 1 and names[0].endswith(".highest")   # the mode window's top
        assert snap.modes[-1] > 14.0
        assert "VIOLATED" in numbers_html(snap)
    finally:
        state.set("D_vertical", 0.04)


def test_bad_control_values_are_refused(state):
    with pytest.raises(ParameterError,
                       match=r"D_vertical must be >= 0.02 and <= 0.08 m; got 0.2"):
        state.set("D_vertical", 0.2)
    with pytest.raises(ParameterError, match="no control 'nonexistent'"):
        state.set("nonexistent", 1.0)
    with pytest.raises(ParameterError, match="mount_model must be one of"):
        state.set("mount_model", "beam")


def _small_problem(preset):
    return DesignProblem(
        preset, [DesignVariable("mounts.*.material.E0", 2e6, 15e6, name="E0"),
                 DesignVariable("mounts.front_vertical.h", 0.015, 0.08,
                                ties=("mounts.rear_vertical.h",), name="h_vertical")],
        PeakForce(n_frequencies=24), [at_most(StaticSag(), 5e-3)], n_elements=8,
        name="small")


def test_optimise_from_here_is_solve_from_here(preset):
    state = ExplorerState(problem=_small_problem(preset))
    state.set("E0", 9e6)
    state.set("h_vertical", 0.03)
    start = dict(state.values)
    seen = []
    result = state.optimise(progress=lambda it, obj: seen.append((it, obj)))
    reference = solve(_small_problem(preset), x0=start, quiet=True)
    assert result.success and reference.success
    for k in start:
        assert result.x[k] == pytest.approx(reference.x[k], rel=1e-9)
        assert state.values[k] == pytest.approx(reference.x[k], rel=1e-9)   # sliders moved
    assert result.fun == pytest.approx(reference.fun, rel=1e-9)
    assert seen and all(it >= 0 for it, _ in seen)        # progress came from IPOPT's log
    # again from elsewhere: the same log file (IPOPT appends), only the new lines are read
    state.set("E0", 3e6)
    again = []
    second = state.optimise(progress=lambda it, obj: again.append((it, obj)))
    assert second.success and again                       # the latest line of each read


def test_the_app_moves_its_sliders_to_the_optimum(preset):
    from mountopt.explorer.app import ExplorerApp
    app = ExplorerApp(ExplorerState(problem=_small_problem(preset), jit=False))
    app.sliders["E0"].value = 9.0                         # MPa, as shown
    assert app.state.values["E0"] == pytest.approx(9e6)
    start = dict(app.state.values)
    job = app.optimise()                                  # a worker process; returns at once
    result = job.wait(timeout=600)                        # applied before wait returns
    assert result is not None and result.success
    reference = solve(_small_problem(preset), x0=start, quiet=True)
    assert result.x["E0"] == pytest.approx(reference.x["E0"], rel=1e-9)
    assert app.sliders["E0"].value == pytest.approx(result.x["E0"] / 1e6)
    assert app.snapshot.objective == pytest.approx(result.objective_after, rel=1e-6)
    assert "optimum" in app.status.value


def test_save_design_round_trips(state, tmp_path):
    state.set("h_horizontal", 0.033)
    try:
        path = state.save(tmp_path / "explored.toml")
        np.testing.assert_array_equal(flatten(load_vehicle(path))[1],
                                      flatten(state.vehicle())[1])
    finally:
        state.set("h_horizontal", 0.04)


def test_ipopt_log_lines_are_read():
    log = ("iter    objective    inf_pr   inf_du lg(mu)  ||d||  lg(rg) alpha_du alpha_pr  ls\n"
           "   0  1.0000000e+00 0.00e+00 1.00e+00  -1.0 0.00e+00    -  0.00e+00 0.00e+00   0\n"
           "  17r 8.2500000e-01 1.10e-03 2.00e-01  -2.5 3.10e-01    -  1.00e+00 5.00e-01f  2\n"
           "Number of Iterations....: 17\n")
    assert parse_iterations(log) == [(0, 1.0), (17, 0.825)]
    assert IpoptProgress(None).options == {}


def test_cli_explore_refuses_a_missing_vehicle_file(tmp_path, capsys):
    from mountopt.cli.main import main
    assert main(["explore", "--vehicle", str(tmp_path / "none.toml")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "none.toml" in err[0]


def test_the_temperature_slider_heats_every_mount(state):
    # the preset's mounts have a temperature: a missing control is a lost control, not a skip
    assert state.temperature_control is not None, "the explorer lost its temperature control"
    t0 = state.temperature
    cold = state.snapshot()
    state.set("temperature", 313.15)                      # 40 °C
    try:
        flat = _flat(state.vehicle())
        temps = {k: v for k, v in flat.items() if k.endswith(".temperature")}
        assert temps and set(temps.values()) == {313.15}
        snap = state.snapshot()
        fresh = PlanarModel(state.vehicle(), mount_model="chain", n_elements=80)
        np.testing.assert_allclose(snap.modes, mode_frequencies(fresh, fresh.p0, "storage"),
                                   rtol=1e-10)
        assert snap.objective == pytest.approx(PeakForce().numeric(fresh, fresh.p0), rel=1e-10)
        # a warmer elastomer is softer at the same frequency: the modes come down
        assert np.all(snap.modes < cold.modes)
        assert state.fixed() == {k: 313.15 for k in temps}   # what optimise passes as fixed=
    finally:
        state.set("temperature", t0)


def test_optimise_at_a_temperature_is_solve_with_it_fixed(preset):
    state = ExplorerState(problem=_small_problem(preset))
    # the preset's mounts have a temperature: a missing control is a lost control, not a skip
    assert state.temperature_control is not None, "the explorer lost its temperature control"
    state.set("temperature", 303.15)
    start = dict(state.values)
    result = state.optimise()
    reference = solve(_small_problem(preset), x0=start, fixed=state.fixed(), quiet=True)
    assert result.success and reference.success
    for k in start:
        assert result.x[k] == pytest.approx(reference.x[k], rel=1e-9)


def test_the_campbell_view_is_the_order_response_of_the_explored_vehicle(state):
    # the preset has a motor: a missing Campbell view is a lost control, not a skip
    assert state.problem.vehicle.motor is not None and hasattr(PlanarModel, "order_response")
    from mountopt.explorer.app import format_value, numbers_html
    state.set("h_vertical", 0.03)
    try:
        snap = state.snapshot()
        cv = snap.campbell
        fresh = PlanarModel(state.vehicle(), mount_model="chain", n_elements=80)
        res = fresh.order_response(rpm=cv["rpm"])
        np.testing.assert_allclose(cv["level"], res.level("mount"), rtol=1e-9)
        np.testing.assert_allclose(cv["frequency"], res.frequency, rtol=1e-12)
        lo, hi = cv["band"]
        inside = (res.frequency >= lo) & (res.frequency <= hi)
        assert cv["band_peak"] == pytest.approx(float(np.max(res.level("mount")[inside])),
                                                rel=1e-9)
        assert f"data-name='order_force'>{format_value(cv['band_peak'])}</span>" in \
            numbers_html(snap)
    finally:
        state.set("h_vertical", 0.04)


def test_the_app_shows_the_temperature_in_celsius_and_sets_kelvin(state):
    # the preset's mounts have a temperature: a missing control is a lost control, not a skip
    assert state.temperature_control is not None, "the explorer lost its temperature control"
    from mountopt.explorer.app import ExplorerApp
    app = ExplorerApp(state)
    t0 = state.temperature
    assert app.temperature.value == pytest.approx(t0 - 273.15)
    app.temperature.value = 40.0                          # °C on the slider
    try:
        assert state.temperature == pytest.approx(313.15)
        assert app.snapshot.temperature == pytest.approx(313.15)
    finally:
        state.set("temperature", t0)


def test_an_invalid_design_is_said_not_drawn():
    from mountopt.explorer.app import numbers_html
    from mountopt.explorer.state import Snapshot
    page = numbers_html(Snapshot(values={}, temperature=None, speed=20.0, mount_model="chain",
                                 error="Vehicle: mounts: no vertical load path"))
    assert "invalid design" in page and "no vertical load path" in page
    assert "mo-value" not in page                         # no stale numbers


def test_cli_explore_refuses_a_bad_port(capsys):
    from mountopt.cli.main import main
    assert main(["explore", "--port", "70000"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "70000" in err[0]


def test_the_served_notebook_opens_the_app_on_the_vehicle_file(tmp_path):
    import nbformat

    from mountopt.explorer.server import app_notebook, voila_command
    from mountopt.io.vehicle_file import save_vehicle
    from mountopt.vehicle.presets import paper_2025
    v = paper_2025()
    bike = dataclasses.replace(v, m_p=1.25 * v.m_p)        # a vehicle unlike the preset
    save_vehicle(bike, tmp_path / "bike.toml")
    nb = nbformat.read(app_notebook(tmp_path / "app.ipynb", tmp_path / "bike.toml",
                                    tmp_path / "out.toml"), as_version=4)
    (cell,) = nb.cells
    scope: dict = {}
    source = cell.source.replace("mountopt.explore(", "app = mountopt.explore(jit=False, ")
    exec(compile(source, "app.ipynb", "exec"), scope)       # the served cell, run here
    app = scope["app"]
    np.testing.assert_array_equal(flatten(app.state.problem.vehicle)[1], flatten(bike)[1])
    assert str(tmp_path / "out.toml") == app.save_path.value
    assert voila_command(tmp_path / "app.ipynb", 8866)[4:7] == [
        "--port=8866", "--no-browser", "--Voila.ip=127.0.0.1"]


def test_cli_explore_refuses_a_port_in_use(capsys):
    import socket

    from mountopt.cli.main import main
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert main(["explore", "--port", str(port)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "in use" in err[0]
