"""Transient responses to road events (MODEL.md section 12) against independent routes.

- a time integration (scipy LSODA, stiff BDF with the exact Jacobian) of the
  Kelvin–Voigt model's ODE, M, C, K read from the oracle's dense assembly;
- Parseval: the time RMS of a stationary random road's response against the
  PSD route of :mod:`mountopt.metrics.comfort`;
- the ramp's exact final state; doubling of record and bandwidth;
- VDV, MTVV and crest factor of hand-computable signals;
- the Excursion metric's graph gradients against central differences of the
  oracle FRF and a numpy inverse FFT.
"""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import hand_formulas
import numpy as np
import oracle
import pytest
from scipy.integrate import solve_ivp

from mountopt import comfort, paper_2025, road
from mountopt.errors import ParameterError
from mountopt.metrics.base import GraphContext
from mountopt.metrics.transient_metrics import Excursion, ShockVDV
from mountopt.physics import iso2631
from mountopt.physics.model import PlanarModel
from mountopt.physics.road_events import Bump, MeasuredProfile, Pothole, Ramp, road_event
from mountopt.physics.topology import DOFS

V = 15.0


def kelvin_voigt_vehicle():
    """The preset with Kelvin–Voigt mounts: E_alpha = 0, beta = 1, loss 0.15 at 10 Hz."""
    v = paper_2025()
    mounts = []
    for mt in v.mounts:
        E0 = mt.material.E0
        c = 0.15 * E0 / (2 * math.pi * 10.0)                 # E_beta·tau [Pa s]
        mat = dataclasses.replace(mt.material, E_alpha=0.0, beta=1.0, tau=1e-3, E_beta=c / 1e-3)
        mounts.append(dataclasses.replace(mt, material=mat))
    return dataclasses.replace(v, mounts=tuple(mounts))


@pytest.fixture(scope="module")
def kv():
    veh = kelvin_voigt_vehicle()
    return veh, PlanarModel(veh, mount_model="spring")


def _ode_response(veh, event, t_eval):
    """x(t) of M x'' + C x' + K x = road forcing, from rest, by a stiff integrator (LSODA)."""
    K1, _, info = oracle.assemble(veh, 1.0, V, mount_model="spring")
    K2, _, _ = oracle.assemble(veh, 3.0, V, mount_model="spring")
    S1, S2 = info["S"], K2 + (2 * math.pi * 3.0) ** 2 * info["M"]
    Ks, C = S1.real, S1.imag / (2 * math.pi)
    assert np.allclose(S2.real, Ks) and np.allclose(S2.imag / (6 * math.pi), C)  # KV: linear
    M = info["M"]
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ Ks, -Minv @ C]])
    iyf, iyr = info["dof_index"]["y_f"], info["dof_index"]["y_r"]
    L, p = event.length, veh.p
    dz = -event.depth * math.pi / L * V                         # ż scale of the half-sine

    amp = -event.depth

    def road(t):
        out = []
        for t0 in (0.0, p / V):
            x = V * (t - t0)
            inside = 0.0 <= x <= L
            out.append((amp * math.sin(math.pi * x / L) if inside else 0.0,
                        dz * math.cos(math.pi * x / L) if inside else 0.0))
        return out

    g = np.zeros((2 * n, 2))
    g[n:, 0] = Minv[:, iyf]
    g[n:, 1] = Minv[:, iyr]

    def rhs(t, s):
        (zf, vf), (zr, vr) = road(t)
        return A @ s + g @ np.array([veh.k_pf * zf + veh.c_pf * vf,
                                     veh.k_pr * zr + veh.c_pr * vr])

    breaks = sorted({0.0, L / V, p / V, p / V + L / V, float(t_eval[-1])})
    s0 = np.zeros(2 * n)
    out = np.zeros((n, t_eval.size))
    for a, b in zip(breaks[:-1], breaks[1:]):
        sel = (t_eval >= a) & (t_eval <= b)
        sol = solve_ivp(rhs, (a, b), s0, method="LSODA", jac=lambda t, s: A, rtol=1e-10,
                        atol=1e-14, t_eval=t_eval[sel], dense_output=True)
        assert sol.success
        out[:, sel] = sol.y[:n]
        s0 = sol.sol(b)
    return out, info


def test_kelvin_voigt_transient_matches_time_integration(kv):
    veh, model = kv
    ev = Pothole(depth=0.05, length=0.5)
    r = model.transient(ev, V, tol=1e-5)
    window = r.time <= 1.0                   # the event and its main ringing, 1 s
    x, info = _ode_response(veh, ev, r.time[window])
    for i, d in enumerate(DOFS):
        peak = np.max(np.abs(x[i]))
        assert np.max(np.abs(r.dofs[d][window] - x[i])) <= 1e-4 * peak, d
    for mt in veh.mounts:
        delta = (info["t_P"][mt.name] - info["t_S"][mt.name]) @ x
        err = np.max(np.abs(r.deflections[mt.name][window] - delta))
        assert err <= 1e-4 * np.max(np.abs(delta)), mt.name
    assert r.tolerance < 1e-4


def test_ramp_ends_raised_with_zero_deflection(preset):
    model = PlanarModel(preset, mount_model="spring")
    H = 0.1
    r = model.transient(Ramp(height=H, length=0.2), V)
    # fixed absolute tolerances (not the package's reported one): 10 µm on a 100 mm kerb
    # (measured: 1.9e-7 m on y_f), 1e-6 rad on the angles
    for d, v in r.dofs.items():
        assert abs(v[0]) < 1e-12
        assert v[-1] == pytest.approx(H if d in ("y", "y_f", "y_r", "y_p") else 0.0,
                                      abs=1e-6 if d in ("theta", "gamma") else 1e-5), d
    for v in r.deflections.values():
        assert abs(v[-1]) <= 1e-3 * np.max(np.abs(v))
    assert r.road[0, -1] == H and r.road[1, -1] == H


def test_static_limit_is_the_rigid_translation(preset):
    """At f -> 0 the road response is a rigid lift: X -> (1 on y, y_f, y_r, y_p), the mount
    deflections and forces vanish (at least like f: the wheelbase delay pitches the vehicle
    by ~ωp/V, and pitch strains the mounts) -- the secular term of the transient uses this."""
    model = PlanarModel(preset, n_elements=4)
    o, o10 = model.outputs([1e-4], V), model.outputs([1e-3], V)
    X = o["X_re"][:, 0]
    expect = np.array([1.0 if d in ("y", "y_f", "y_r", "y_p") else 0.0 for d in DOFS])
    assert np.allclose(X, expect, atol=1e-6)
    for name in ("qP", "FS"):
        a = np.abs(o[name + "_re"] + 1j * o[name + "_im"] - (o["qS_re"] if name == "qP" else 0))
        b = np.abs(o10[name + "_re"] + 1j * o10[name + "_im"]
                   - (o10["qS_re"] if name == "qP" else 0))
        assert np.all(a <= 0.12 * b)                           # ~ 1e-4/1e-3


def test_doubling_record_or_halving_dt_stays_within_reported_tolerance(preset):
    model = PlanarModel(preset, n_elements=8)
    ev = Bump(height=0.03, length=1.0)
    r = model.transient(ev, 30.0)
    T, dt = r.record.duration, r.record.dt
    longer = model.transient(ev, 30.0, duration=2 * T, dt=dt, check=False)
    finer = model.transient(ev, 30.0, duration=T, dt=dt / 2, check=False)
    n = r.time.size
    for other, step in ((longer, 1), (finer, 2)):
        for name in ("y", "y_p", "gamma"):
            ref = other.dofs[name][:step * n:step]
            assert np.max(np.abs(r.dofs[name] - ref)) <= 2 * r.tolerance * np.max(np.abs(ref))
        for name, v in r.deflections.items():
            ref = other.deflections[name][:step * n:step]
            assert np.max(np.abs(v - ref)) <= 2 * r.tolerance * np.max(np.abs(ref))
    assert r.tolerance < 1e-3


def test_parseval_time_rms_matches_psd_route(preset):
    """A random-phase road of ISO 8608 class C: the time RMS of a_w over one period of the
    road equals the PSD route a_w = sqrt(∫ |Wk A|² G df) within the Riemann sum of the
    road's lines (spacing 0.1 Hz) against the comfort module's quadrature."""
    model = PlanarModel(preset, mount_model="spring")
    speed, period, dx = 20.0, 200.0, 0.01
    n = np.arange(10, 201) / period                             # 0.05 ... 1 cycle/m
    dn = 1.0 / period
    Gd = road.psd(n * speed, speed, "average") * speed           # spatial PSD [m³]
    rng = np.random.default_rng(7)
    phase = rng.uniform(0, 2 * np.pi, n.size)
    x = np.arange(0.0, 2 * period + dx / 2, dx)
    z = (np.sqrt(2 * Gd * dn)[None, :] * np.cos(2 * np.pi * np.outer(x, n) + phase)).sum(1)
    r = model.transient(MeasuredProfile(distance=x, height=z), speed, duration=26.0, dt=0.01,
                        check=False)
    i0 = int(round(period / speed / r.dt))
    a = r.weighted_seat_acceleration[i0:i0 + int(round(period / speed / r.dt))]
    rms_time = float(np.sqrt(np.mean(a**2)))
    band = ((n[0] - dn / 2) * speed, (n[-1] + dn / 2) * speed)
    f = np.geomspace(*band, 600)
    acc = model.frequency_response(f, speed).acceleration("y")
    rms_psd = comfort.weighted_rms_acceleration(acc, f, road.psd(f, speed, "average"), "Wk",
                                                band)
    assert rms_time == pytest.approx(rms_psd, rel=1e-3)      # measured: 1.5e-4


def test_shock_metrics_of_hand_signals():
    dt, A = 1e-4, 2.0
    t = np.arange(0.0, 10.0 + dt / 2, dt)
    s = A * np.sin(2 * np.pi * 3.0 * t)                       # 30 whole periods in 10 s
    assert iso2631.vdv(s, dt) == pytest.approx((A**4 * 3 * 10.0 / 8) ** 0.25, rel=1e-8)
    assert iso2631.mtvv(s, dt) == pytest.approx(A / math.sqrt(2), rel=1e-6)
    assert iso2631.crest_factor(s, dt) == pytest.approx(math.sqrt(2), rel=1e-6)
    tau = 0.2                                                  # half-sine pulse in 10 s
    p = np.where(t <= tau, A * np.sin(np.pi * np.minimum(t, tau) / tau), 0.0)
    assert iso2631.vdv(p, dt) == pytest.approx((A**4 * 3 * tau / 8) ** 0.25, rel=1e-8)
    assert iso2631.mtvv(p, dt) == pytest.approx(A * math.sqrt(tau / 2), rel=1e-6)
    assert iso2631.crest_factor(p, dt) == pytest.approx(math.sqrt(2 * 10.0 / tau), rel=1e-4)
    with pytest.raises(ParameterError, match="dt"):
        iso2631.vdv(s, 0.0)


def _halfsine_ft(f, depth, L, speed):
    """Independent: Z(f) of −d·sin(πVt/L) on [0, L/V], by the textbook formula."""
    w, tau = 2 * np.pi * f, L / speed
    a = np.pi / tau
    den = a**2 - w**2
    near = np.abs(den) < 1e-9 * a**2
    Z = -depth * a * (1 + np.exp(-1j * w * tau)) / np.where(near, 1.0, den)
    return np.where(near, 1j * depth * tau / 2, Z)


def _oracle_excursion_samples(veh, mount, rec, t_grid, ev):
    f = rec.frequencies
    res = oracle.response(veh, f, V, "road", mount_model="spring")
    _, _, info = oracle.assemble(veh, 1.0, V, mount_model="spring")
    g = info["t_P"][mount] - info["t_S"][mount]
    d = res["x"] @ g[:8]
    c = np.zeros(8 * t_grid.size // 2 + 1, dtype=complex)
    c[1:f.size + 1] = d * _halfsine_ft(f, ev.depth, ev.length, V)
    y = np.fft.irfft(c, 8 * t_grid.size) * (8 * t_grid.size / rec.duration)
    return (y - y[0])[::8] ** 2


def test_excursion_value_and_gradient_against_oracle_fd(kv):
    veh, model = kv
    ev = Pothole(depth=0.05, length=0.5)
    metric = Excursion(ev, V, mount="rear_vertical", clearance=0.008, n_times=160)
    t = metric.time_grid(model)
    rec = metric.record_for(model)
    ref = _oracle_excursion_samples(veh, "rear_vertical", rec, t, ev)
    num = metric.numeric_samples(model, model.p0, t)
    assert np.allclose(num, ref, rtol=1e-8, atol=1e-12 * ref.max())
    assert metric.numeric(model, model.p0) == pytest.approx(math.sqrt(ref.max()), rel=1e-8)
    p = ca.MX.sym("p", len(model.p0))
    ctx = GraphContext(model, p)
    s = metric.samples(ctx, metric.grid_parameter(ctx, "grid"))
    q, q0 = ctx.parameter_column()
    j = int(np.argmax(ref))
    J = ca.Function("J", [p, q], [ca.jacobian(s[j], p)])(model.p0, q0).full().ravel()
    names = model.parameter_names
    for path, attr, mount in (("mounts.rear_vertical.material.E0", "E0", "rear_vertical"),
                              ("mounts.rear_vertical.D", "D", "rear_vertical"),
                              ("k_r", None, None)):
        k = names.index(path)
        h = 1e-5 * model.p0[k]
        vals = []
        for sgn in (1, -1):
            if mount is None:
                v2 = dataclasses.replace(veh, **{path: model.p0[k] + sgn * h})
            else:
                mounts = []
                for mt in veh.mounts:
                    if mt.name == mount and attr == "E0":
                        mt = dataclasses.replace(mt, material=dataclasses.replace(
                            mt.material, E0=mt.material.E0 + sgn * h))
                    elif mt.name == mount:
                        mt = dataclasses.replace(mt, **{attr: getattr(mt, attr) + sgn * h})
                    mounts.append(mt)
                v2 = dataclasses.replace(veh, mounts=tuple(mounts))
            vals.append(_oracle_excursion_samples(v2, "rear_vertical", rec, t, ev)[j])
        fd = (vals[0] - vals[1]) / (2 * h)
        assert J[k] == pytest.approx(fd, rel=1e-5), path


def test_excursions_of_two_mounts_share_one_road_response_with_their_own_values(kv):
    """Two mounts' excursions through one event, built in two scopes (two constraints of an
    NLP), make one call of the mapped model; each keeps its own rows (the oracle's)."""
    veh, model = kv
    ev = Pothole(depth=0.05, length=0.5)
    p = ca.MX.sym("p", len(model.p0))
    ctx = GraphContext(model, p)
    rows, refs = [], []
    for k, mount in enumerate(("front_vertical", "rear_vertical")):
        metric = Excursion(ev, V, mount=mount, n_times=80)
        with ctx.scope(f"constraint{k}"):
            rows.append(metric.samples(ctx, metric.grid_parameter(ctx, f"grid{k}")))
        refs.append(_oracle_excursion_samples(veh, mount, metric.record_for(model),
                                              metric.time_grid(model), ev))
    q, q0 = ctx.parameter_column()
    fn = ca.Function("s", [p, q], rows)
    calls = [k for k in range(fn.n_instructions())
             if fn.instruction_id(k) == ca.OP_CALL]
    assert len(calls) == 1
    for got, ref in zip(fn(model.p0, q0), refs):
        assert np.allclose(np.array(got).ravel(), ref, rtol=1e-8, atol=1e-12 * ref.max())
    assert not np.allclose(refs[0], refs[1], rtol=1e-3)      # two different mounts' rows


def test_the_excursions_of_every_mount_choose_one_record_on_a_model(kv, monkeypatch):
    """The automatic record reads every mount's channel: the excursions of all mounts through
    one event choose it once per model (not once per mount), and it is choose_record's."""
    from mountopt.metrics import transient_metrics
    from mountopt.physics.road_transient import choose_record

    veh, _ = kv
    model = PlanarModel(veh, mount_model="spring")
    ev = Pothole(depth=0.05, length=0.5)
    calls = []

    def counted(*args, **kwargs):
        calls.append(args[1:3])
        return choose_record(*args, **kwargs)

    monkeypatch.setattr(transient_metrics, "choose_record", counted)
    recs = [Excursion(ev, V, mount=m.name, n_times=20).record_for(model) for m in veh.mounts]
    assert len(calls) == 1 and len(recs) == len(veh.mounts) >= 2
    ref = choose_record(model, ev, V, None, 1e-3, channels=("delta",))
    assert all(r == ref for r in recs)
    other = Excursion(ev, 2 * V, mount=veh.mounts[0].name, n_times=20).record_for(model)
    assert len(calls) == 2 and other == choose_record(model, ev, 2 * V, None, 1e-3,
                                                      channels=("delta",))


def test_the_mounts_of_one_event_share_its_response_and_a_long_grid_its_matrices(kv, monkeypatch):
    """The excursions of every mount through one event, at one design, evaluate the road
    response once; a long time grid (the record after a window: its cos/sin matrices kept)
    gives the samples of the same grid evaluated in short pieces, and the same numbers again
    from the kept matrices."""
    veh, _ = kv
    model = PlanarModel(veh, mount_model="spring")
    ev = Pothole(depth=0.05, length=0.5)
    metrics = [Excursion(ev, V, mount=m.name, n_times=20) for m in veh.mounts]
    rec = metrics[0].record_for(model)
    calls = []
    real = model.outputs

    def counted(*args, **kwargs):
        calls.append(args[:2])
        return real(*args, **kwargs)

    monkeypatch.setattr(model, "outputs", counted)
    p = model.parameters({"mounts.*.material.E0": 1.1 * veh.mounts[0].material.E0})
    t = np.arange(2048) * (rec.duration / 2048)
    long_ = [m.numeric_samples(model, p, t) for m in metrics]
    assert len(calls) == 1 and len(metrics) >= 2
    for m, y in zip(metrics, long_):
        short = np.concatenate([m.numeric_samples(model, p, c) for c in np.array_split(t, 8)])
        assert np.allclose(short, y, rtol=1e-12, atol=1e-12 * y.max()) and y.max() > 0
        assert np.array_equal(m.numeric_samples(model, p, t), y)
    assert len(calls) == 1

def test_shock_vdv_graph_equals_numeric_and_transient(preset):
    model = PlanarModel(preset, mount_model="spring")
    ev = Bump(height=0.03, length=1.0)
    m = ShockVDV(ev, 30.0)
    p = ca.MX.sym("p", len(model.p0))
    ctx = GraphContext(model, p)
    e = m.symbolic(ctx)
    q, q0 = ctx.parameter_column()
    sym = float(ca.Function("v", [p, q], [e])(model.p0, q0))
    assert sym == pytest.approx(m.numeric(model, model.p0), rel=1e-10)
    assert sym == pytest.approx(model.transient(ev, 30.0).vdv(), rel=1e-3)


def test_events_and_records_are_validated(tmp_path, preset):
    with pytest.raises(ParameterError, match="depth"):
        Pothole(depth=-0.05, length=0.5)
    with pytest.raises(ParameterError, match="length"):
        Bump(height=0.03, length=0.0)
    with pytest.raises(ParameterError, match="height"):
        Ramp(height=float("nan"), length=0.2)
    with pytest.raises(ParameterError, match="sorted"):
        MeasuredProfile(distance=[0.0, 2.0, 1.0], height=[0.0, 0.0, 0.0])
    with pytest.raises(ParameterError, match="finite"):
        MeasuredProfile(distance=[0.0, 1.0], height=[0.0, math.inf])
    with pytest.raises(ParameterError, match="one of"):
        road_event("speed bump", 0.05, 0.5)
    model = PlanarModel(preset, mount_model="spring")
    with pytest.raises(ParameterError, match="longer"):
        model.transient(Bump(height=0.03, length=20.0), 15.0, duration=1.0)
    csv = tmp_path / "road.csv"
    csv.write_text("distance_m,height_m\n0,0\n1,0.01\n2,0.0\n")
    prof = MeasuredProfile.from_csv(csv)
    assert prof.final_height == 0.0 and prof.extent == 2.0
    csv.write_text("distance_m,height_m\n0,0\n1,abc\n")
    with pytest.raises(ParameterError, match="line 3"):
        MeasuredProfile.from_csv(csv)


def test_the_test_weighting_is_the_standards():
    # MODEL.md section 6: |W_k| ≈ 0.48 at 1 Hz, 1.05 at 6.3 Hz, 0.77 at 16 Hz
    assert np.abs(hand_formulas.wk([1.0, 6.3, 16.0])) == pytest.approx([0.48, 1.05, 0.77], abs=0.01)


def test_seat_acceleration_and_shock_metrics_against_the_oracle(preset):
    """a_seat = ÿ + seat_x·θ̈ at seat_x = 0.4 m, Wk-weighted, VDV and MTVV (1 s window),
    each from the oracle's road response, a textbook half-sine transform, the weighting of
    MODEL.md section 6 (tests/support/hand_formulas.py) and a Fourier sum."""
    model = PlanarModel(preset, mount_model="spring")
    H, L, seat_x = 0.03, 1.0, 0.4
    r = model.transient(Bump(height=H, length=L), V, duration=2.5, dt=1 / 600, seat_x=seat_x,
                        check=False)
    f, T = r.record.frequencies, r.record.duration
    x = oracle.response(preset, f, V, "road", mount_model="spring")["x"]
    acc = -(2 * np.pi * f) ** 2 * (x[:, 0] + seat_x * x[:, 1])
    Z = -_halfsine_ft(f, H, L, V)                              # a bump: −(pothole of −H)
    ph = 2 * np.pi * np.outer(r.time, f)

    def series(Y):
        return (2 / T) * (np.cos(ph) @ Y.real - np.sin(ph) @ Y.imag)

    a = series(acc * Z)
    aw = series(hand_formulas.wk(f) * acc * Z)
    assert np.max(np.abs(r.seat_acceleration - a)) <= 1e-7 * np.max(np.abs(a))
    assert np.max(np.abs(r.weighted_seat_acceleration - aw)) <= 1e-7 * np.max(np.abs(aw))
    dt = r.dt
    assert r.vdv() == pytest.approx(np.trapezoid(aw**4, dx=dt) ** 0.25, rel=1e-6)
    n = int(round(1.0 / dt))                                   # ISO 2631-1: τ = 1 s
    cum = np.concatenate([[0.0], np.cumsum((aw[1:] ** 2 + aw[:-1] ** 2) / 2) * dt])
    run = np.sqrt((cum - np.concatenate([np.zeros(n), cum[:-n]])) / 1.0)
    assert r.mtvv() == pytest.approx(run.max(), rel=1e-6)


def test_piecewise_linear_spectrum_of_a_ramp_equals_the_ramp():
    r = Ramp(height=0.1, length=0.3)
    m = MeasuredProfile(distance=[0.0, 0.3, 2.0], height=[0.0, 0.1, 0.1])
    f = np.linspace(0.5, 200.0, 50)
    assert np.allclose(r.spectrum(f, V), m.spectrum(f, V), rtol=1e-12, atol=0)
    tt = np.linspace(0.0, 0.3 / V, 200001)                   # the ramp part by quadrature
    fk = 7.0
    num = np.trapezoid(r.profile(V * tt) * np.exp(-2j * np.pi * fk * tt), tt)
    num += 0.1 * np.exp(-2j * np.pi * fk * tt[-1]) / (2j * np.pi * fk)    # the step's tail
    assert r.spectrum(fk, V) == pytest.approx(num, rel=1e-8)
    # closed form of both: Z = Ż/(iω), Ż = (H/τ)(1 − e^{−iωτ})/(iω), τ = L/V
    w, tau = 2 * np.pi * f, 0.3 / V
    closed = -0.1 * (1 - np.exp(-1j * w * tau)) / (tau * w**2)
    assert np.allclose(r.spectrum(f, V), closed, rtol=1e-10, atol=0)
    assert np.allclose(m.spectrum(f, V), closed, rtol=1e-10, atol=0)


def test_a_window_before_the_peak_is_checked_against_the_whole_record(kv):
    """With rows over a window that ends before the excursion's peak, the check reports
    the record's peak after the window (the oracle's on a 2^15-point grid, to the check's
    sampling of 20 points per period of f_max), with no grid point to move there; with
    the window over the whole record it is the plain check."""
    veh, model = kv
    ev = Pothole(depth=0.05, length=0.5)
    whole = Excursion(ev, V, mount="rear_vertical", n_times=160)
    rec = whole.record_for(model)
    t = np.arange(2**15) * (rec.duration / 2**15)
    ref = np.sqrt(_oracle_excursion_samples(veh, "rear_vertical", rec, t, ev))
    early = Excursion(ev, V, mount="rear_vertical", n_times=8, window=0.02)
    chk = early.check(model, model.p0)
    assert chk.grid_peak < 0.5 * ref.max()
    assert chk.refined_peak == pytest.approx(ref[t >= 0.02].max(), rel=1e-4)
    assert chk.points.size == 0 and "after the 0.02 s window" in chk.where
    full = Excursion(ev, V, mount="rear_vertical", n_times=160, window=rec.duration)
    assert full.check(model, model.p0) == whole.check(model, model.p0)
