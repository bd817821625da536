"""PlanarModel against the independent dense oracle, and against physical laws."""

import dataclasses

import casadi as ca
import numpy as np
import oracle
import pytest
from oracle_compare import compare_with_oracle
from vehicles import perturbed_vehicle

from mountopt import ParameterError, paper_2025, unflatten
from mountopt.physics import DOFS, EXCITATIONS, PlanarModel

TOL = 1e-9


def _compare(veh, mount_model, N, excitation, V, f):
    compare_with_oracle(veh, mount_model, N, excitation, V, f, TOL)


@pytest.mark.parametrize("mount_model,N", [("chain", 1), ("chain", 5), ("chain", 30),
                                           ("chain", 0), ("spring", 0), ("rod", 0)])
@pytest.mark.parametrize("excitation", EXCITATIONS)
def test_against_oracle_preset(mount_model, N, excitation):
    f = np.logspace(-1, np.log10(5000), 23)
    for V in (10.0, 30.0):
        _compare(paper_2025(), mount_model, N, excitation, V, f)


@pytest.mark.parametrize("excitation", EXCITATIONS)
def test_against_oracle_n100(excitation):
    # Below ~0.3 Hz at N = 100 the dense oracle's own rounding (entries 2k - m w^2 with
    # k = 101 A E/h; the chain's condition grows as N^2) reaches 1e-9: checked with
    # 40-digit arithmetic, the condensed model is the more accurate of the two there.
    f = np.logspace(np.log10(0.3), np.log10(5000), 15)
    _compare(paper_2025(), "chain", 100, excitation, 20.0, f)


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("mount_model", ["chain", "spring", "rod"])
def test_against_oracle_perturbed_layouts(seed, mount_model):
    """Randomly perturbed vehicles with a third, inclined mount and mixed N."""
    veh = perturbed_vehicle(seed)
    f = np.logspace(-1, np.log10(5000), 17)
    names = veh.mount_names
    N = {n: int(k) for n, k in zip(names, [3, 7, 1, 12, 5])} if mount_model == "chain" else 0
    for exc in EXCITATIONS:
        _compare(veh, mount_model, N, exc, 15.0, f)


def test_mixed_mount_models_against_oracle():
    veh = perturbed_vehicle(7)
    mm = dict(zip(veh.mount_names, ["chain", "rod", "spring", "chain", "rod"]))
    N = dict(zip(veh.mount_names, [4, 0, 0, 9, 0]))
    f = np.logspace(-1, np.log10(5000), 13)
    model = PlanarModel(veh, mm, N)
    fr = model.frequency_response(f, 25.0, "powertrain_moment")
    o = oracle.response(veh, f, 25.0, "powertrain_moment", mm, N)
    X = np.column_stack([fr[d] for d in DOFS])
    assert np.max(np.abs(X - o["x"]) / np.abs(o["x"]).max(axis=1, keepdims=True)) < TOL


def test_dynamic_stiffness_is_symmetric():
    for veh in (paper_2025(), perturbed_vehicle(4)):
        for mm in ("chain", "spring", "rod"):
            model = PlanarModel(veh, mm, 20)
            for f in (0.5, 13.0, 1400.0, 4500.0):
                K = model.dynamic_stiffness(f)
                assert np.abs(K - K.T).max() <= 1e-14 * np.abs(K).max()


@pytest.mark.parametrize("mount_model", ["chain", "spring", "rod"])
def test_passivity(mount_model):
    """The mean power that the road or the powertrain force puts in is >= 0."""
    veh = perturbed_vehicle(5)
    model = PlanarModel(veh, mount_model, 40)
    f = np.logspace(-1, np.log10(8000), 400)
    w = 2 * np.pi * f
    for V in (10.0, 30.0):
        fr = model.frequency_response(f, V, "road")
        y_road_r = np.exp(-1j * w * veh.p / V)
        F_f = (veh.k_pf + 1j * w * veh.c_pf) * (1 - fr["y_f"])      # road on front tyre
        F_r = (veh.k_pr + 1j * w * veh.c_pr) * (y_road_r - fr["y_r"])
        power = 0.5 * np.real(np.conj(F_f) * 1j * w + np.conj(F_r) * 1j * w * y_road_r)
        assert np.all(power >= -1e-12 * np.abs(F_f) * w)
    for exc, dof in (("powertrain_fx", "x_p"), ("powertrain_fy", "y_p"),
                     ("powertrain_moment", "gamma")):
        fr = model.frequency_response(f, 20.0, exc)
        power = 0.5 * np.real(1j * w * fr[dof])        # unit real force times velocity
        assert np.all(power >= -1e-12 * w * np.abs(fr[dof]))


def test_static_limits():
    veh = paper_2025()
    model = PlanarModel(veh, "chain", 80)
    f = np.array([1e-4])
    fr = model.frequency_response(f, 30.0, "road")
    for d in ("y", "y_f", "y_r", "y_p"):
        assert abs(fr[d][0] - 1.0) < 1e-4            # wheelbase delay w p / V = 3e-5
    assert abs(fr["theta"][0]) < 1e-4
    # unit vertical powertrain force, quasi-static: the powertrain is in equilibrium, so
    # the mounts carry what the swing arm does not (F_T + F_sa = F, moments balance)
    fr = model.frequency_response(f, 30.0, "powertrain_fy")
    X = {d: fr[d][0] for d in DOFS}
    c, s = np.cos(veh.phi), np.sin(veh.phi)
    q_pivot = c * (X["x_p"] + veh.y_sa * X["gamma"]) + s * (X["y_p"] - veh.x_sa * X["gamma"])
    F_sa = veh.k_sa * (q_pivot - (c * X["x_r"] + s * X["y_r"]))   # tension on the powertrain
    FT = fr.transmitted_force[0]
    assert FT[0] + F_sa * c == pytest.approx(0.0, abs=1e-6)
    assert FT[1] + F_sa * s == pytest.approx(1.0, abs=1e-6)
    # the static load share against a hand calculation: the rear axle floats in x on the
    # undamped swing arm, so at f -> 0 the link carries no axial force and the mounts take it all
    assert FT[1].real == pytest.approx(1.0, abs=1e-6)
    assert abs(F_sa) < 1e-6
    # and the same through the oracle
    o = oracle.response(veh, f, 30.0, "powertrain_fy", "chain", 80)
    assert o["F_T"][0, 1].real == pytest.approx(FT[1].real, abs=1e-8)


def test_n0_chain_equals_spring():
    veh = paper_2025()
    f = np.logspace(-1, 3.7, 50)
    a = PlanarModel(veh, "chain", 0).frequency_response(f, 20.0, "road")
    b = PlanarModel(veh, "spring").frequency_response(f, 20.0, "road")
    assert np.abs(a.transmitted_force - b.transmitted_force).max() == 0.0


def test_params_without_rebuild_match_new_model():
    veh = paper_2025()
    model = PlanarModel(veh, "chain", 10)
    v2 = dataclasses.replace(veh, k_f=18e3, m_p=110.0)
    f = np.logspace(0, 3, 20)
    a = model.frequency_response(f, 20.0, "road", params={"k_f": 18e3, "m_p": 110.0})
    b = PlanarModel(v2, "chain", 10).frequency_response(f, 20.0, "road")
    c = model.frequency_response(f, 20.0, "road", params=v2)
    assert np.abs(a["y"] - b["y"]).max() < 1e-14
    assert np.abs(c["y"] - b["y"]).max() < 1e-14


def test_gradient_against_finite_differences():
    veh = paper_2025()
    model = PlanarModel(veh, "chain", 80)
    f = np.logspace(0, np.log10(4000), 12)
    F = model.frf(f.size)
    names = ["k_f", "c_r", "m_p", "I_p", "phi", "mounts.front_vertical.D",
             "mounts.rear_vertical.h", "mounts.front_horizontal.material.E0",
             "mounts.rear_horizontal.material.alpha", "mounts.front_vertical.on_powertrain.x"]
    idx = [model.parameter_names.index(n) for n in names]
    p = ca.MX.sym("p", len(model.p0))
    out = F(p, ca.DM(f).T, 20.0, ca.DM([0, 0, 1, 0]))
    J = 0.5 * ca.sumsqr(out[2]) + 0.5 * ca.sumsqr(out[3])       # sum |F_T|^2 / 2
    g = ca.Function("g", [p], [J, ca.gradient(J, p)])
    val, grad = g(model.p0)
    grad = np.asarray(grad).ravel()

    def oracle_J(p):            # the independent dense assembly, not the graph checked
        ft = oracle.response(unflatten(veh, p), f, 20.0, "powertrain_fy", n_elements=80)["F_T"]
        return 0.5 * float(np.sum(np.abs(ft) ** 2))

    assert oracle_J(model.p0) == pytest.approx(float(val), rel=1e-9)
    for i in idx:
        h = 1e-4 * max(abs(model.p0[i]), 1e-3)     # the dense solve's round-off: not smaller
        pp, pm = model.p0.copy(), model.p0.copy()
        pp[i] += h
        pm[i] -= h
        fd = (oracle_J(pp) - oracle_J(pm)) / (2 * h)
        assert grad[i] == pytest.approx(fd, rel=1e-4, abs=1e-8 * abs(float(val))), \
            model.parameter_names[i]


def test_mount_profile_matches_oracle_internal_dofs():
    veh = paper_2025()
    model = PlanarModel(veh, "chain", 12)
    f = np.array([5.0, 900.0, 1500.0, 4200.0])
    prof = model.mount_profile("front_vertical", f, 30.0, "powertrain_fy")
    o = oracle.response(veh, f, 30.0, "powertrain_fy", "chain", 12)
    z = o["internal"]["front_vertical"]
    assert prof.shape == (4, 14)
    assert np.abs(prof[:, 1:-1] - z).max() / np.abs(z).max() < 1e-10


def test_bad_inputs():
    veh = paper_2025()
    with pytest.raises(ParameterError, match="mount_model for mount 'front_vertical'"):
        PlanarModel(veh, "beam")
    with pytest.raises(ParameterError, match="n_elements for mount 'front_vertical' must be"):
        PlanarModel(veh, "chain", -1)
    with pytest.raises(ParameterError, match="n_elements for mount 'front_vertical' must be"):
        PlanarModel(veh, "chain", 2.5)
    with pytest.raises(ParameterError, match="names unknown mounts"):
        PlanarModel(veh, "chain", {"nope": 3})
    model = PlanarModel(veh, "spring")
    with pytest.raises(ParameterError, match="f_hz must be finite and > 0 Hz; got -1.0"):
        model.frequency_response([-1.0, 2.0])
    with pytest.raises(ParameterError, match="speed must be > 0 m/s; got 0.0"):
        model.frequency_response([1.0], speed=0.0)
    with pytest.raises(ParameterError, match="excitation must be one of"):
        model.frequency_response([1.0], excitation="wind")
    with pytest.raises(ParameterError, match="profile needs a chain mount"):
        model.mount_profile("front_vertical", [1.0])


def test_jit_without_compiler_is_a_clear_error(monkeypatch):
    import mountopt.physics.model as mm
    monkeypatch.setattr(mm.shutil, "which", lambda name: None)
    with pytest.raises(RuntimeError, match="needs a C compiler, and 'gcc' was not found"):
        PlanarModel(paper_2025(), "spring", jit=True)


def test_models_of_one_structure_share_the_graph_and_keep_their_numbers():
    """A second vehicle of the same structure takes the first one's Function (not rebuilt)
    and still gives its own response (against the oracle)."""
    v1 = paper_2025()
    v2 = dataclasses.replace(v1, k_f=18e3, m_p=110.0)
    m1, m2 = PlanarModel(v1, "chain", 6), PlanarModel(v2, "chain", 6)
    assert m1.frf_1 is m2.frf_1
    f = np.logspace(0, np.log10(4000), 9)
    _compare(v2, "chain", 6, "powertrain_fy", 20.0, f)
    a = m2.frequency_response(f, 20.0, "powertrain_fy")
    b = m1.frequency_response(f, 20.0, "powertrain_fy")
    o = oracle.response(v2, f, 20.0, "powertrain_fy", "chain", 6)
    assert np.max(np.abs(a.transmitted_force - o["F_T"])) <= TOL * np.max(np.abs(o["F_T"]))
    assert np.max(np.abs(a.transmitted_force - b.transmitted_force)) > 1e-3 * np.max(
        np.abs(o["F_T"]))
    # a receiver's point is a number of the graph: a moved one gets a Function of its own
    moved = dataclasses.replace(v1, receivers=tuple(
        (n, dataclasses.replace(pt, x=pt.x + 0.1)) for n, pt in v1.receivers))
    m3 = PlanarModel(moved, "chain", 6)
    assert m3.frf_1 is not m1.frf_1
    r1, r3 = (m.outputs(f[:2], 20.0, "powertrain_fy")["RY_re"] for m in (m1, m3))
    assert not np.allclose(r1, r3)


def test_a_remembered_parameter_vector_is_a_copy_and_a_bad_one_still_raises():
    model = PlanarModel(paper_2025(), "spring")
    p = model.parameters()
    q = model.parameters(p)                  # validated and remembered
    q[:] = -1.0                              # the caller's copy, not the remembered one
    np.testing.assert_array_equal(model.parameters(p), p)
    bad = p.copy()
    bad[model.parameter_names.index("mounts.front_vertical.h")] = -0.01
    for _ in range(2):
        with pytest.raises(ParameterError, match="mounts.front_vertical.h"):
            model.parameters(bad)


def test_frf_cut_to_some_outputs_gives_the_same_numbers_and_derivatives():
    """frf_outputs(n, names): the per-frequency Function cut to the outputs named (their
    derivatives then compute no other output) gives frf(n)'s numbers and Jacobian (frf is
    checked against the oracle above) bit for bit, made once per (n, names)."""
    veh = paper_2025()
    model = PlanarModel(veh, "chain", 6)
    f = np.linspace(1.0, 120.0, 7)
    names = ("qP_re", "qS_im")
    cut, whole = model.frf_outputs(f.size, names), model.frf(f.size)
    p = ca.MX.sym("p", len(model.p0))
    args = (p, ca.DM(f).T, 15.0, ca.DM([1, 0, 0, 0]))
    a = ca.vertcat(*[ca.vec(o) for o in cut(*args)])
    full = dict(zip(whole.name_out(), whole(*args)))
    b = ca.vertcat(*[ca.vec(full[n]) for n in names])
    fa = ca.Function("a", [p], [a, ca.jacobian(a, p)])
    fb = ca.Function("b", [p], [b, ca.jacobian(b, p)])
    for u, v in zip(fa(model.p0), fb(model.p0)):
        assert np.array_equal(np.array(ca.densify(u)), np.array(ca.densify(v)))
    assert cut.name_out() == list(names) and model.frf_outputs(f.size, names) is cut
    with pytest.raises(ParameterError, match="qP_x"):
        model.frf_outputs(f.size, ("qP_x",))
