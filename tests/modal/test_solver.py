"""Complex modes: against the dense oracle, the clamped chain, and the FRF peaks."""

import dataclasses
import math

import numpy as np
import oracle
import pytest
import scipy.linalg as sla
from scipy.optimize import brentq
from vehicles import perturbed_vehicle

from mountopt import Material, ParameterError, paper_2025
from mountopt.modal import RIGID_LABELS, assemble_system, modes
from mountopt.physics import PlanarModel
from mountopt.plotting import plot_modes
from mountopt.vehicle.validation import plausibility_checks


def _undamped(v):
    """No viscous dampers, real constant moduli (E_alpha = E_beta = 0)."""
    mounts = tuple(dataclasses.replace(mt, material=dataclasses.replace(
        mt.material, E_alpha=0.0, E_beta=0.0)) for mt in v.mounts)
    return dataclasses.replace(v, c_f=0.0, c_r=0.0, c_pf=0.0, c_pr=0.0, mounts=mounts)


def _light(v):
    """Dampers x 0.02 and a low-loss modulus that still depends on frequency.

    E = 5.5 MPa + 10 MPa (i w tau)^0.05: |E| grows 17 % from 1 Hz to 1 kHz,
    loss factor about 0.04, so peaks sit within ~2 zeta^2 of the modes.
    """
    mat = Material(E0=5.5e6, E_alpha=0.0, E_beta=10e6, tau=1e-9, alpha=0.1, beta=0.05,
                   rho=1100.0)
    return dataclasses.replace(v, c_f=0.02 * v.c_f, c_r=0.02 * v.c_r, c_pf=0.02 * v.c_pf,
                               c_pr=0.02 * v.c_pr,
                               mounts=tuple(dataclasses.replace(mt, material=mat)
                                            for mt in v.mounts))


def _oracle_MK(v, N, f1=3.0, f2=7.0):
    """M and K0 of an undamped, rate-independent vehicle from K(w) = K0 - w^2 M at two w."""
    K1 = oracle.assemble(v, f1, 30.0, "chain", N)[0]
    K2 = oracle.assemble(v, f2, 30.0, "chain", N)[0]
    w1, w2 = 2 * np.pi * f1, 2 * np.pi * f2
    M = (K1 - K2).real / (w2**2 - w1**2)
    K0 = K1.real + w1**2 * M
    assert np.max(np.abs(K1.imag)) == 0.0
    return M, K0


@pytest.mark.parametrize("vehicle_fn", [lambda: _undamped(paper_2025()),
                                        lambda: _undamped(perturbed_vehicle(3))])
def test_undamped_frequencies_match_dense_oracle(vehicle_fn):
    v = vehicle_fn()
    N = 4
    M, K0 = _oracle_MK(v, N)
    w_ref = np.sqrt(sla.eigh(K0, M, eigvals_only=True))
    res = modes(v, n_elements=N)
    assert len(res) == M.shape[0]                       # one mode per DOF
    np.testing.assert_allclose(2 * np.pi * res.frequencies, w_ref, rtol=1e-8)
    assert np.max(np.abs(res.damping_ratios)) < 1e-10
    # M and K of this module are the oracle's (same DOF order)
    sys_ = assemble_system(v, n_elements=N)
    np.testing.assert_allclose(sys_.M.toarray(), M, rtol=0, atol=1e-12 * M.max())
    np.testing.assert_allclose(sys_.K(5.0).toarray().real, K0, rtol=0,
                               atol=1e-9 * np.abs(K0).max())


def test_damped_modes_solve_the_oracle_problem_at_their_own_frequency():
    """(lam^2 M + lam C + K(w*)) phi = 0 with w* = Im lam, M, C, K from the oracle."""
    v = perturbed_vehicle(5)
    N = 3
    res = modes(v, n_elements=N, f_max=3000.0)
    assert len(res) >= 8
    nodamp = dataclasses.replace(v, c_f=0.0, c_r=0.0, c_pf=0.0, c_pr=0.0)
    for m in res:
        lam = m.eigenvalue
        f_star = lam.imag / (2 * np.pi)
        K_full, _, info = oracle.assemble(v, f_star, 30.0, "chain", N)
        K_nod = oracle.assemble(nodamp, f_star, 30.0, "chain", N)[0]
        w = 2 * np.pi * f_star
        Mo = info["M"]
        C = (K_full - K_nod) / (1j * w)
        K = K_nod + w**2 * Mo                              # K(w*) without inertia
        phi = m.shape
        r = (lam**2 * Mo + lam * C + K) @ phi
        scale = (abs(lam) ** 2 * np.abs(Mo) + abs(lam) * np.abs(C) + np.abs(K)) @ np.abs(phi)
        assert np.max(np.abs(r) / np.max(scale)) < 1e-9, m.label
        assert m.converged
        assert m.damping_ratio > 0                         # passive: every mode decays


def mount_modulus(mat, omega):
    """Independent numpy complex modulus, principal branch of (i w tau)^a."""
    z = 1j * omega * mat.tau
    return mat.E0 + mat.E_alpha * z**mat.alpha + mat.E_beta * z**mat.beta


@pytest.fixture
def unchecked():
    """Clamping mounts are crushed under the powertrain's weight: a numerical device,
    not a vehicle (the whole-vehicle checks off, the field ranges kept)."""
    with plausibility_checks(False):
        yield


def clamping(v, big=1e4):
    """Mounts 1e4 times lighter and softer (E/rho kept): to them the bodies are as heavy
    as 1e4 times their mass (beyond the mass range of a vehicle), so the ends are clamped."""
    def light(mt):
        mat = mt.material
        return dataclasses.replace(mt, material=dataclasses.replace(
            mat, E0=mat.E0 / big, E_alpha=mat.E_alpha / big, E_beta=mat.E_beta / big,
            rho=mat.rho / big))
    return dataclasses.replace(v, mounts=tuple(light(mt) for mt in v.mounts))


def test_internal_modes_match_clamped_chain_with_consistent_modulus(unchecked):
    """Very heavy bodies clamp the mount ends: lam^2 m + E(w*) g_n = 0, w* = Im lam.

    g_n = (N + 1) A/h * 2 (1 - cos(n pi/(N + 1))), m = rho A h / N; the
    consistent w* is the root of Im(i sqrt(E(w) g_n/m)) = w, and
    zeta = sin(arg E(w*)/2).
    """
    v = paper_2025()
    heavy = clamping(v)
    N = 6
    res = modes(heavy, n_elements=N, f_max=3500.0)
    mt = v.mounts[0]
    mat = mt.material
    m_bar = mt.mass / N
    for n in (1, 2):
        g = (N + 1) * mt.area / mt.h * 2 * (1 - math.cos(n * math.pi / (N + 1)))

        def lam_of(w, g=g):
            return 1j * np.sqrt(mount_modulus(mat, w) * g / m_bar)

        w_star = brentq(lambda w, f=lam_of: f(w).imag - w, 100.0, 1e6, xtol=1e-12)
        lam = lam_of(w_star)
        found = [m for m in res if m.label.startswith(f"mount internal {n} ")]
        assert len(found) == 4                               # one per mount
        for m in found:
            assert m.eigenvalue == pytest.approx(lam, rel=1e-6)
            assert m.damping_ratio == pytest.approx(
                math.sin(np.angle(mount_modulus(mat, w_star)) / 2), rel=1e-5)
    # a modulus frozen at another frequency (here 10 Hz) would be > 5 % off
    assert abs(abs(lam_of(2 * np.pi * 10.0)) / abs(lam) - 1) > 0.05


@pytest.mark.parametrize("rep, N", [("chain", 7), ("rod", 0), ("spring", 0)])
def test_condensed_dynamic_stiffness_is_planar_models(rep, N):
    """Eliminating the internal DOFs of M, C, K(w) (+ the rod remainder) at real w gives
    PlanarModel's condensed 8x8 (the package's closed-form chain and exact rod)."""
    v = perturbed_vehicle(2)
    sys_ = assemble_system(v, mount_model=rep, n_elements=N, rod_modes=3)
    model = PlanarModel(v, mount_model=rep, n_elements=N)
    for f in (3.0, 900.0, 2500.0, 6000.0):
        D = sys_.dynamic_stiffness(f)
        a, b = slice(0, 8), slice(8, None)
        cond = D[a, a] - D[a, b] @ np.linalg.solve(D[b, b], D[b, a]) if D.shape[0] > 8 \
            else D
        ref = model.dynamic_stiffness(f)
        np.testing.assert_allclose(cond, ref, rtol=0, atol=1e-9 * np.abs(ref).max())


def test_rod_internal_modes_match_clamped_rod(unchecked):
    """Heavy bodies: lam = i (n pi/h) sqrt(E(w*)/rho), w* = Im lam, to 1e-7."""
    v = paper_2025()
    heavy = clamping(v)
    res = modes(heavy, mount_model="rod", f_max=3500.0)
    mt = v.mounts[0]
    for n in (1, 2):
        def lam_of(w, n=n):
            E = mount_modulus(mt.material, w)
            return 1j * n * math.pi / mt.h * np.sqrt(E / mt.material.rho)

        w_star = brentq(lambda w, f=lam_of: f(w).imag - w, 100.0, 1e6, xtol=1e-12)
        found = [m for m in res if m.label.startswith(f"mount internal {n} ")]
        assert len(found) == 4
        for m in found:
            assert m.eigenvalue == pytest.approx(lam_of(w_star), rel=1e-7)


def test_chain_modes_converge_to_rod_modes_at_first_order():
    """Chain internal mode 1 errs by ~1/(2N) (masses rho A h/N, none at the ends); the
    rigid-body modes agree with the rod's to 1e-5 at N = 40."""
    v = paper_2025()
    rod = modes(v, mount_model="rod", f_max=2000.0)
    errs = []
    for N in (20, 40):
        ch = modes(v, n_elements=N, f_max=2000.0)
        assert ch.labels == rod.labels
        e = np.abs(ch.frequencies / rod.frequencies - 1)
        errs.append(e[-4:].max())
        if N == 40:
            assert e[:8].max() < 1e-5
    assert errs[0] == pytest.approx(1 / (2 * 20), rel=0.15)
    assert errs[0] / errs[1] == pytest.approx(2.0, rel=0.05)


def _peak(f, a):
    i = int(np.argmax(a))
    assert 0 < i < f.size - 1, "peak at the edge of the window"
    return f[i]


_INPUT = {"sprung bounce": ("road", "y"), "sprung pitch": ("road", "theta"),
          "front hop": ("road", "y_f"), "rear hop": ("road", "y_r"),
          "powertrain x": ("powertrain_fx", "x_p"), "powertrain y": ("powertrain_fy", "y_p"),
          "powertrain pitch": ("powertrain_moment", "gamma"),
          "swing-arm axial (x_r)": ("powertrain_fx", "x_r")}


@pytest.mark.parametrize("rep, N", [("chain", 10), ("rod", 0)])
def test_modes_are_the_peaks_of_planar_model_responses(rep, N):
    """Lightly damped vehicle: the receptance peak of each mode's own DOF lies at
    f_n*sqrt(1 - 2 zeta^2) within the grid step; mount internal modes at the F_T peak."""
    v = _light(paper_2025())
    res = modes(v, mount_model=rep, n_elements=N, f_max=2000.0)
    assert sorted(m.label for m in res if not m.label.startswith("mount internal")) == \
        sorted(RIGID_LABELS.values())
    assert len(res) == 12
    model = PlanarModel(v, mount_model=rep, n_elements=N)
    rel_step = 2e-5
    for m in res:
        f = m.frequency * (1 + rel_step * np.arange(-1500, 1501))
        zeta = m.damping_ratio
        assert 0 < zeta < 0.03
        if m.label in _INPUT:
            exc, dof = _INPUT[m.label]
            a = np.abs(model.frequency_response(f, 30.0, exc)[dof])   # V: road input only
            expected = m.frequency * math.sqrt(1 - 2 * zeta**2)
            tol = 2 * rel_step + 2 * zeta**2                    # grid + modal interference
        else:                                                   # 4 coupled internal modes
            a = model.frequency_response(f, 30.0, "powertrain_fy").transmitted_force_norm
            expected = m.frequency
            tol = zeta                                          # within the cluster's bandwidth
        assert _peak(f, a) == pytest.approx(expected, rel=tol), m.label


def test_preset_powertrain_modes_are_mobility_peaks():
    """Preset damping: the velocity response to the matching powertrain load peaks at f_n
    (exact for a viscous single DOF), within 1 % of the modes 10-40 % apart."""
    v = paper_2025()
    N = 10
    res = modes(v, n_elements=N, f_max=500.0)
    model = PlanarModel(v, n_elements=N)
    for label in ("powertrain x", "powertrain y", "powertrain pitch",
                  "swing-arm axial (x_r)"):
        (m,) = res.find(label)
        exc, dof = _INPUT[label]
        f = np.linspace(0.8, 1.2, 4001) * m.frequency
        vel = f * np.abs(model.frequency_response(f, 30.0, exc)[dof])
        assert _peak(f, vel) == pytest.approx(m.frequency, rel=0.01), label


def test_preset_table_labels_and_chain_vs_spring():
    v = paper_2025()
    chain = modes(v, n_elements=20, f_max=2000.0)
    spring = modes(v, mount_model="spring")
    assert len(spring) == 8
    rigid = [m for m in chain if not m.label.startswith("mount internal")]
    # the mounts weigh 0.055 kg against bodies of 15-200 kg: the rigid modes barely move
    np.testing.assert_allclose([m.frequency for m in rigid], spring.frequencies, rtol=2e-3)
    assert [m.label for m in rigid] == spring.labels
    internal = [m for m in chain if m.label.startswith("mount internal 1 ")]
    assert len(internal) == 4
    # MODEL.md: first internal resonance about 1.4 kHz
    assert all(1.2e3 < m.frequency < 1.6e3 for m in internal)
    for m in chain:
        assert sum(m.energy.values()) == pytest.approx(1.0)
    text = chain.table()
    assert "sprung bounce" in text and "front hop" in text and "zeta" in text
    assert str(chain) == text


def test_n_modes_f_max_and_errors():
    v = paper_2025()
    r = modes(v, n_elements=3, n_modes=5)
    assert len(r) == 5
    assert np.all(np.diff(r.frequencies) >= 0)
    assert all(m.frequency <= 20.0 for m in modes(v, n_elements=3, f_max=20.0))
    with pytest.raises(ParameterError, match="f_max"):
        modes(v, mount_model="rod")
    with pytest.raises(ParameterError, match="f_max"):
        modes(v, f_max=-1.0)
    model = PlanarModel(v, mount_model="spring")
    assert len(modes(model)) == 8


def test_plot_modes_returns_axes():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ax = plot_modes(modes(paper_2025(), n_elements=3, f_max=2000.0))
    assert ax.get_xlabel().startswith("natural frequency")
    plt.close("all")
