"""The motor's orders (MODEL.md section 10) against the oracle, hand sums and physical laws."""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np
import oracle
import pytest

from mountopt.errors import ConfigError, ParameterError
from mountopt.io.vehicle_file import dump_vehicle, loads_vehicle
from mountopt.metrics.base import GraphContext
from mountopt.metrics.order_force import OrderForce
from mountopt.physics.model import PlanarModel
from mountopt.vehicle import Motor, MotorOrder, paper_2025, paper_motor, unflatten
from mountopt.vehicle.motor import channel_weights

N_SMALL = 8


def _oracle_H(veh, f, V, N=N_SMALL):
    """Oracle responses per unit channel at frequencies f: {channel: response dict}."""
    return {c: oracle.response(veh, f, V, c, "chain", N)
            for c in ("powertrain_fx", "powertrain_fy", "powertrain_moment")}


def _torque(n, load=1.0):
    """λ·T(n) of the preset motor by hand from MODEL.md section 10's literals:
    110 N·m up to n_base, 40 kW/Ω above."""
    omega = 2 * math.pi * np.asarray(n, dtype=float) / 60
    return load * np.minimum(110.0, 40e3 / omega)


def _amplitudes(motor, k, n, load=1.0):
    """(a_x, a_y, a_M) of order k at speeds n, written here from MODEL.md section 10 (not
    the package's channel_weights): a_M = r·λ·T(n)·e^{iφ}; a_x = U·Ω²·e^{iφ},
    a_y = −i·U·Ω²·e^{iφ} (a rotating force, independent of the load)."""
    n = np.asarray(n, dtype=float)
    omega = 2 * math.pi * n / 60
    T = load * np.minimum(motor.T_max, motor.P_max / omega)
    a = [np.zeros(n.shape, complex) for _ in range(3)]
    for term in motor.orders:
        if term.order != k:
            continue
        e = np.exp(1j * term.phase)
        if term.channel == "moment":
            a[2] = a[2] + term.ratio * T * e
        else:
            a[0] = a[0] + term.unbalance * omega**2 * e
            a[1] = a[1] - 1j * term.unbalance * omega**2 * e
    return a


def test_the_hand_amplitudes_are_the_package_weights():
    """The two routes agree at full and part load, below and above n_base (the hand one
    has the literals of MODEL.md section 10 in _torque)."""
    m = paper_motor()
    n = np.array([1500.0, 5000.0])
    for load in (1.0, 0.5, 0.2):
        assert np.allclose(_amplitudes(m, 24.0, n, load)[2], 0.02 * _torque(n, load),
                           rtol=1e-14)
        for k in (1.0, 24.0, 96.0):
            re, im = channel_weights(m, k, n, load)
            pkg = [np.asarray(r) + 1j * np.asarray(i) for r, i in zip(re, im)]
            for x, y in zip(pkg, _amplitudes(m, k, n, load)):
                assert np.allclose(x, y, rtol=1e-13, atol=0)


@pytest.mark.parametrize("order, load", [(1.0, 1.0), (24.0, 1.0), (96.0, 1.0), (24.0, 0.5),
                                         (1.0, 0.3)])
def test_each_order_is_the_frequency_response_times_the_amplitudes_oracle(preset, order,
                                                                           load):
    model = PlanarModel(preset, n_elements=N_SMALL)
    n = np.array([1200.0, 3000.0, 5500.0])
    res = model.order_response(rpm=n, orders=[order], load=load)
    motor = preset.motor
    f = order * n / 60
    a = _amplitudes(motor, order, n, load)
    assert res.torque == pytest.approx(_torque(n, load), rel=1e-14)
    for j in range(n.size):                      # V from the speed tie, one oracle call each
        H = _oracle_H(preset, f[j], motor.road_speed(n[j]))
        parts = [H[c] for c in ("powertrain_fx", "powertrain_fy", "powertrain_moment")]
        x = sum(aa[j] * h["x"][0] for aa, h in zip(a, parts))
        ft = sum(aa[j] * h["F_T"][0] for aa, h in zip(a, parts))
        assert np.allclose(res.responses["gamma"][0, j], x[7], rtol=1e-8, atol=0)
        assert np.allclose(res.net_force[0, j], ft, rtol=1e-8, atol=1e-12 * np.abs(ft).max())
        for name in res.mount_forces:
            fs = sum(aa[j] * h["mount_force"][name][0] for aa, h in zip(a, parts))
            assert res.mount_forces[name][0, j] == pytest.approx(fs, rel=1e-8)
    assert np.allclose(res.frequency[0], f)


def test_channels_of_one_order_add_coherently_by_hand(preset):
    # order 1 with a ripple moment (φ = 0.7) and an unbalance (φ = -1.1) on the same order
    motor = Motor(pole_pairs=4, slots=48, T_max=110.0, P_max=40e3, n_max=6000.0,
                  reduction=4.5, rolling_radius=0.32,
                  orders=(MotorOrder(order=1, ratio=0.05, phase=0.7),
                          MotorOrder(order=1, channel="unbalance", unbalance=2e-3, phase=-1.1)))
    model = PlanarModel(preset, n_elements=N_SMALL)
    n = 900.0
    res = model.order_response(motor, [n])
    f, V = n / 60, motor.road_speed(n)
    H = _oracle_H(preset, f, V)
    W = 2 * math.pi * n / 60
    aM = 0.05 * 110.0 * np.exp(0.7j)               # below n_base: T = T_max
    U = 2e-3 * W**2 * np.exp(-1.1j)
    aX, aY = U, -1j * U                            # rotating force
    for name in res.mount_forces:
        hand = (aM * H["powertrain_moment"]["mount_force"][name][0]
                + aX * H["powertrain_fx"]["mount_force"][name][0]
                + aY * H["powertrain_fy"]["mount_force"][name][0])
        assert res.mount_forces[name][0, 0] == pytest.approx(hand, rel=1e-8)


def test_orders_add_in_power(preset):
    model = PlanarModel(preset, n_elements=N_SMALL)
    res = model.order_response(rpm=[2000.0, 4000.0])
    FT = res.net_force                                   # (K, n, 2)
    by_hand = np.sqrt(np.sum(np.abs(FT) ** 2, axis=(0, 2)))
    assert res.overall_level("net") == pytest.approx(by_hand, rel=1e-12)
    per_mount = [np.sqrt(np.sum(np.abs(z) ** 2, axis=0)) for z in res.mount_forces.values()]
    assert res.overall_level("mount") == pytest.approx(np.max(per_mount, axis=0), rel=1e-12)
    # the power sum lies between the largest order and the plain sum of the orders
    L = res.level("net")
    assert np.all(res.overall_level("net") >= L.max(axis=0))
    assert np.all(res.overall_level("net") <= L.sum(axis=0))


def test_ripple_moment_reaches_the_frame_as_a_couple(preset):
    """Under a pure ripple moment in 1-5 kHz the net force nearly cancels, every mount
    pushes, and M_T is the sum of the mount forces' moments (the oracle's forces)."""
    motor = dataclasses.replace(paper_motor(), orders=(MotorOrder(order=48, ratio=0.01),))
    model = PlanarModel(preset)                           # N = 80
    n = np.array([1500.0, 3000.0, 5000.0])                # 1.2, 2.4, 4.0 kHz
    res = model.order_response(motor, n)
    ratio = res.level("net") / res.level("mount")
    assert np.all(ratio < 0.25)
    arms = {mt.name: mt.on_frame.x * math.sin(mt.angle) - mt.on_frame.y * math.cos(mt.angle)
            for mt in preset.mounts}
    for j, nj in enumerate(n):
        o = oracle.response(preset, 48 * nj / 60, motor.road_speed(nj), "powertrain_moment",
                            "chain", 80)
        a = 0.01 * float(_torque(nj))
        MT = sum(arms[m] * a * o["mount_force"][m][0] for m in arms)
        assert res.net_moment[0, j] == pytest.approx(MT, rel=1e-7)


def _tilted_frame_points(veh):
    """The vehicle with every frame point S_i off the x axis (S_y of a few centimetres) and
    the mounts turned by 20°: each arm's S_y·cos term matters (on the preset S_y = 0)."""
    mounts = []
    for mt, dy in zip(veh.mounts, (0.04, -0.03, 0.05, -0.06)):
        mounts.append(dataclasses.replace(
            mt, angle=mt.angle + math.radians(20.0),
            on_frame=dataclasses.replace(mt.on_frame, y=mt.on_frame.y + dy)))
    return dataclasses.replace(veh, mounts=tuple(mounts))


def test_net_moment_is_the_cross_product_of_frame_points_and_forces_oracle(preset):
    """M_T = Σ_i (S_i × F_S,i e_i)_z = S_x·F_y − S_y·F_x (MODEL.md section 10) on a vehicle
    with S_y ≠ 0, the forces from the oracle, at part load."""
    veh = _tilted_frame_points(preset)
    model = PlanarModel(veh, n_elements=N_SMALL)
    motor = dataclasses.replace(paper_motor(), orders=(MotorOrder(order=48, ratio=0.01),))
    n = np.array([1500.0, 4500.0])
    res = model.order_response(motor, n, load=0.7)
    for j, nj in enumerate(n):
        o = oracle.response(veh, 48 * nj / 60, motor.road_speed(nj), "powertrain_moment",
                            "chain", N_SMALL)
        a = 0.01 * _torque(nj, 0.7)
        MT = 0.0
        for mt in veh.mounts:
            F = a * o["mount_force"][mt.name][0] * np.array([math.cos(mt.angle),
                                                              math.sin(mt.angle)])
            MT += mt.on_frame.x * F[1] - mt.on_frame.y * F[0]      # (S × F)_z
        assert res.net_moment[0, j] == pytest.approx(MT, rel=1e-8)
        # and the net force is the vector sum of the same mount forces
        FT = sum(a * o["mount_force"][mt.name][0] * np.array([math.cos(mt.angle),
                                                              math.sin(mt.angle)])
                 for mt in veh.mounts)
        assert np.allclose(res.net_force[0, j], FT, rtol=1e-8, atol=1e-10 * np.abs(FT).max())


def test_traction_curve_speed_tie_and_unbalance():
    m = paper_motor()
    assert m.n_base == pytest.approx(40e3 / 110.0 * 60 / (2 * math.pi))
    eps = 1e-6
    assert m.torque(m.n_base * (1 - eps)) == pytest.approx(m.torque(m.n_base * (1 + eps)),
                                                           rel=1e-5)
    hi = np.array([4000.0, 5000.0, 6000.0])
    assert m.power(hi) == pytest.approx(np.full(3, 40e3), rel=1e-12)
    assert m.torque([2000.0]) == pytest.approx([110.0])
    assert m.torque(hi, load=0.3) == pytest.approx(0.3 * m.torque(hi), rel=1e-14)
    v = m.road_speed(6000.0)
    assert v == pytest.approx(2 * math.pi * 100 * 0.32 / 4.5)
    assert m.rpm(v) == pytest.approx(6000.0, rel=1e-14)
    # unbalance force grows as Ω²
    f1 = abs(_amplitudes(m, 1.0, [1000.0])[0][0])
    f2 = abs(_amplitudes(m, 1.0, [3000.0])[0][0])
    assert f2 / f1 == pytest.approx(9.0, rel=1e-12)
    assert f1 == pytest.approx(4e-5 * (2 * math.pi * 1000 / 60) ** 2)


def test_unbalance_static_limit(preset):
    """Far below the powertrain modes the transmitted force of order 1 is the
    unbalance force itself (the swing arm carries no static force)."""
    model = PlanarModel(preset, n_elements=N_SMALL)
    n = np.array([3.0, 6.0, 12.0])                         # 0.05-0.2 Hz
    res = model.order_response(rpm=n, orders=[1.0])
    a = _amplitudes(preset.motor, 1.0, n)
    err = np.abs(res.net_force[0, :, 0] / a[0] - 1) + np.abs(res.net_force[0, :, 1] / a[1] - 1)
    assert err[0] < 2e-3
    assert err[0] < err[1] < err[2]                     # converging as n -> 0


def test_order_force_gradient_against_oracle_finite_differences(preset):
    model = PlanarModel(preset, n_elements=N_SMALL)
    of = OrderForce(orders=(24.0,), n_speeds=5, rpm=(2600.0, 6000.0))
    lay = of.layout(model)
    p = ca.MX.sym("p", len(model.parameter_names))
    J = of.symbolic(GraphContext(model, p))
    F = ca.Function("J", [p], [J, ca.gradient(J, p)])
    val, grad = F(model.p0)
    grad = np.asarray(grad).ravel()
    seg = np.floor(lay.grid / 1e7 + 1e-9).astype(int)
    n = lay.grid - seg * 1e7
    names = list(model.mounts)

    def oracle_value(veh):
        vals = []
        for x, s in zip(n, seg):
            o = oracle.response(veh, 24 * x / 60, 1.0, "powertrain_moment", "chain", N_SMALL)
            a = 0.02 * float(_torque(x))
            vals.append(abs(a * o["mount_force"][names[lay.mounts[s]]][0]))
        return max(vals)

    assert float(val) == pytest.approx(oracle_value(preset), rel=1e-8)
    idx = {k: i for i, k in enumerate(model.parameter_names)}
    for name in ("mounts.front_vertical.material.E0", "mounts.front_vertical.h", "I_p"):
        v0 = model.p0[idx[name]]
        h = 1e-5 * v0
        up = oracle_value(unflatten(preset, {name: v0 + h}))
        dn = oracle_value(unflatten(preset, {name: v0 - h}))
        assert grad[idx[name]] == pytest.approx((up - dn) / (2 * h), rel=2e-4)


def test_order_force_quantities_and_rms(preset):
    model = PlanarModel(preset, n_elements=N_SMALL)
    n = np.linspace(2500.0, 6000.0, 41)                 # order 24 in band: 2500-6000 rpm
    res = model.order_response(rpm=n, orders=[24.0])
    for q, lv in (("mount", res.level("mount")), ("net", res.level("net")),
                  ("moment", res.level("moment"))):
        of = OrderForce(orders=(24.0,), quantity=q, n_speeds=41)
        assert of.numeric(model, model.p0) == pytest.approx(lv.max(), rel=1e-10)
        rms = OrderForce(orders=(24.0,), quantity=q, n_speeds=41, aggregate="rms")
        if q == "mount":
            ms = [np.trapezoid(np.abs(z[0]) ** 2 / 2, n) for z in res.mount_forces.values()]
            ref = math.sqrt(max(ms) / 5000.0)
        else:
            ref = math.sqrt(np.trapezoid(lv[0] ** 2 / 2, n) / 5000.0)
        assert rms.numeric(model, model.p0) == pytest.approx(ref, rel=1e-10)


def test_order_force_at_a_few_speeds_equals_the_order_response(preset):
    """A peak check's local search asks for a point or two at a time (the one-point
    Function of the segment's order, OrderForce._point_squares): the squared levels equal
    the run-up's order response at those speeds, for every quantity and each (order,
    mount) segment."""
    from mountopt.metrics.order_force import FEW_POINTS
    model = PlanarModel(preset, n_elements=N_SMALL)
    n = np.array([2600.0, 4400.0])                      # order 24 in band: 2500-6000 rpm
    assert n.size <= FEW_POINTS
    res = model.order_response(rpm=n, orders=[24.0])
    names = list(model.mounts)
    for q in ("mount", "net", "moment"):
        of = OrderForce(orders=(24.0,), quantity=q, n_speeds=41)
        lay = of.layout(model)
        for sg in range(lay.orders.size):
            got = of.numeric_samples(model, model.p0, sg * 1e7 + n)
            ref = (np.abs(res.mount_forces[names[lay.mounts[sg]]][0]) if q == "mount"
                   else res.level(q)[0])
            assert got == pytest.approx(ref ** 2, rel=1e-10)
    # its one-point Functions were used: one per order, which the mounts of "mount" share
    assert len(model.__dict__["_order_point_squares"]) == 1 + 1 + 1


def test_epigraph_optimum_equals_the_dense_grid_maximum(preset):
    from mountopt.design import DesignProblem, DesignVariable
    model_n = 6
    of = OrderForce(orders=(48.0,), rpm=(1250.0, 5000.0), n_speeds=41)
    prob = DesignProblem(vehicle=preset, n_elements=model_n, name="orders_small",
                         variables=[DesignVariable("mounts.*.material.E_beta", 50e6, 1000e6,
                                                   name="E_beta"),
                                    DesignVariable("mounts.*.h", 0.03, 0.06, name="h")],
                         objective=of)
    from mountopt.design.solve import solve
    r = solve(prob, quiet=True)
    assert r.success, r.message
    model = PlanarModel(r.vehicle, n_elements=model_n)
    lay = of.layout(model)
    dense = of.fine_grid(lay, lay.grid, 400)
    true = of.numeric(model, model.p0, dense)
    assert r.fun == pytest.approx(true, rel=2e-3)
    assert r.objective_fine == pytest.approx(true, rel=1e-3)
    # the report names the order and the motor speed of each active row, not the run-up's
    # folded coordinate, and the frequency is k·n/60
    import re
    where = r.epigraph_labels()[of.name]
    assert where and all(w.startswith("order 48 at ") for w in where)
    for w in where:
        rpm, f = map(float, re.fullmatch(r"order 48 at (\S+) rpm \((\S+) Hz\)", w).groups())
        assert 1250.0 <= rpm <= 5000.0 and f == pytest.approx(48 * rpm / 60, abs=0.06)
    assert f"epigraph active at {where[0]}" in r.table()
    (pc,) = r.peak_checks.values()
    assert pc.where.startswith("order 48 at ") and f"{pc.f_peak:.1f} Hz" in pc.where


def test_vehicle_file_round_trip_with_motor(preset):
    text = dump_vehicle(preset)
    assert "[vehicle.motor]" in text and 'n_max = "6000 rpm"' in text
    assert loads_vehicle(text) == preset
    no_motor = dataclasses.replace(preset, motor=None)
    assert loads_vehicle(dump_vehicle(no_motor)) == no_motor
    bad = text.replace('channel = "moment"', 'channel = "torque"', 1)
    with pytest.raises(ConfigError, match=r"vehicle\.motor\.orders\[1\]"):
        loads_vehicle(bad)
    with pytest.raises(ConfigError, match="n_max"):
        loads_vehicle(text.replace('n_max = "6000 rpm"', 'n_max = "6000 m"'))


def test_bad_input_is_rejected(preset):
    with pytest.raises(ParameterError, match="order"):
        MotorOrder(order=-24, ratio=0.01)
    with pytest.raises(ParameterError, match="channel"):
        MotorOrder(order=24, channel="torque")
    with pytest.raises(ParameterError, match="order 1"):
        MotorOrder(order=2, channel="unbalance", unbalance=1e-5)
    with pytest.raises(ParameterError, match="pole_pairs"):
        dataclasses.replace(paper_motor(), pole_pairs=0)
    with pytest.raises(ParameterError, match="Motor or None"):
        dataclasses.replace(preset, motor="PMSM")
    m = paper_motor()
    for bad in (0.0, -10.0, 6500.0, math.nan):
        with pytest.raises(ParameterError, match="rpm"):
            m.check_rpm([1000.0, bad])
    with pytest.raises(ParameterError, match="load"):
        m.torque(2000.0, load=1.5)
    model = PlanarModel(preset, n_elements=N_SMALL)
    with pytest.raises(ParameterError, match="no order"):
        model.order_response(rpm=[1000.0], orders=[12.0])
    with pytest.raises(ParameterError, match="has no motor"):
        PlanarModel(dataclasses.replace(preset, motor=None),
                    n_elements=N_SMALL).order_response(rpm=[1000.0])
    with pytest.raises(ParameterError, match="quantity"):
        OrderForce(quantity="torque")
    with pytest.raises(ParameterError, match="aggregate"):
        OrderForce(aggregate="mean")
    with pytest.raises(ParameterError, match="rpm"):
        OrderForce(motor=m, rpm=(1000.0, 9000.0))
    with pytest.raises(ParameterError, match="band"):
        OrderForce(motor=m, orders=(1.0,))          # order 1 never reaches 1 kHz
    with pytest.raises(ParameterError, match="load"):
        OrderForce(load=-0.1)


def test_motor_orders_file_is_the_python_problem():
    from mountopt.problems import motor_orders

    from mountopt.io.problem_file import (
        load_problem_file,
        loads_problem,
        problems_equal,
        shipped_problem_files,
    )
    from mountopt.io.problem_writer import dump_problem
    spec = load_problem_file(shipped_problem_files()["motor_orders"])
    ref = motor_orders.make_problem()
    assert problems_equal(spec.problem, ref)
    assert isinstance(spec.problem.terms[0][1], OrderForce)
    assert spec.problem.terms[0][1] == ref.terms[0][1]
    again = loads_problem(dump_problem(spec.problem)).problem     # the writer knows OrderForce
    assert again.terms[0][1] == ref.terms[0][1]


def test_campbell_command_writes_the_map_and_the_worst_crossings(tmp_path, capsys):
    from mountopt.cli import main
    out = tmp_path / "camp"
    assert main(["campbell", "--out", str(out), "--rpm", "1000:6000:250",
                 "--n-elements", str(N_SMALL)]) == 0
    text = capsys.readouterr().out
    for name in ("campbell.png", "campbell.csv", "order_cuts.png", "order_cuts.csv",
                 "overall.png", "crossings.csv"):
        assert (out / name).stat().st_size > 100
    data = np.genfromtxt(out / "campbell.csv", delimiter=",", names=True)
    assert data.size == 4 * 21                          # 4 orders x 21 speeds
    res = PlanarModel(paper_2025(), n_elements=N_SMALL).order_response(
        rpm=np.arange(1000.0, 6001.0, 250.0))
    worst = res.worst_crossings()[0]
    assert f"{worst['order']:g}" in text and f"{worst['level']:.4e}" in text
    assert np.max(data["F_S_max"][(data["frequency_hz"] >= 1e3)
                                  & (data["frequency_hz"] <= 5e3)]) == pytest.approx(
        worst["level"], rel=1e-12)
    crossings = (out / "crossings.csv").read_text().splitlines()
    assert crossings[0].startswith("order,rpm,frequency_hz")
    for bad in (["--rpm", "1000:9000:500"], ["--rpm", "6000:1000:500"], ["--load", "1.5"],
                ["--quantity", "torque"], ["--vehicle", str(tmp_path / "none.toml")]):
        assert main(["campbell", "--out", str(out), *bad]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err


def test_order_force_as_sensitivity_target_constraint_and_sweep_column(preset):
    from mountopt.analysis.sensitivity import elasticities
    from mountopt.design import DesignProblem, DesignVariable, at_most
    from mountopt.design.solve import solve
    from mountopt.studies import Evaluate, sweep
    model = PlanarModel(preset, n_elements=N_SMALL)
    of = OrderForce(orders=(24.0,), n_speeds=25, quantity="moment", name="order_moment")
    name = "mounts.front_vertical.material.E0"
    sens = elasticities(model, of, params=[name])
    i = model.parameter_names.index(name)
    v0, h = model.p0[i], 1e-6 * model.p0[i]

    def at(v):
        p = model.p0.copy()
        p[i] = v
        return of.numeric(model, p)

    fd = (at(v0 + h) - at(v0 - h)) / (2 * h)
    d = float(sens.derivative[list(sens.names).index(name)])
    assert d == pytest.approx(fd, rel=1e-5)
    # as a constraint: the optimum meets the bound on a grid twice as fine
    cap = 0.8 * of.numeric(model, model.p0)
    prob = DesignProblem(vehicle=preset, n_elements=N_SMALL, name="orders_constraint",
                         variables=[DesignVariable("mounts.*.h", 0.02, 0.06, name="h")],
                         objective=OrderForce(orders=(48.0,), n_speeds=41),
                         constraints=[at_most(of, cap)])
    r = solve(prob, quiet=True)
    assert r.success, r.message
    m1 = PlanarModel(r.vehicle, n_elements=N_SMALL)
    assert of.fine(m1, m1.p0) <= cap * (1 + 2e-3)
    # as a sweep column: each row is the metric of that vehicle
    s = sweep(Evaluate(preset, {"order_force": of}, n_elements=N_SMALL),
              {name: [4e6, 6e6]}, executor="serial", progress=False)
    col = s.to_frame()["order_force"].to_numpy()
    assert col == pytest.approx([at(4e6), at(6e6)], rel=1e-10)


def test_the_order_responses_of_a_part_of_the_outputs_are_those_of_all(preset):
    # combine() of the outputs a metric reads (OrderForce.order_outputs) gives the same
    # (re, im) pairs as of every output, for real and complex (unbalance) amplitudes
    from mountopt.physics.order_run_up import combine, order_columns, points_function

    model = PlanarModel(preset, n_elements=N_SMALL)
    motor = dataclasses.replace(paper_motor(), orders=(
        *paper_motor().orders, MotorOrder(order=1, channel="unbalance", unbalance=2e-3,
                                          phase=-1.1)))
    ks, n = [24.0, 24.0, 1.0], np.array([3000.0, 4000.0, 5000.0])
    f, V, u, ri, ii = order_columns(motor, ks, n, 1.0)
    assert any(i >= 0 for i in ii)                  # the unbalance has an imaginary part
    out = dict(zip(model.frf_1.name_out(), points_function(model, f.shape[1])(
        model.p0, f, V, u)))
    every = combine(out, ri, ii)
    for need in (OrderForce().order_outputs(), OrderForce(quantity="net").order_outputs()):
        part = combine({k: v for k, v in out.items() if k.rsplit("_", 1)[0] in need}, ri, ii)
        assert set(part) == set(need) & set(every)
        for k, (re, im) in part.items():
            assert np.array_equal(re, every[k][0]) and np.array_equal(im, every[k][1])
