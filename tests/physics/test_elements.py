"""Mount elements: closed-form chain against the recurrence, rod limit, resonances, passivity."""

import math

import numpy as np
import pytest

from mountopt.physics import chain_2x2, chain_profile, complex_modulus, rod_2x2, spring_2x2
from mountopt.physics import complex_pairs as cc
from mountopt.vehicle import paper_material

A = math.pi * 0.04**2 / 4
H = 0.04
RHO = 1100.0
MAT = paper_material()


def modulus(f):
    m = MAT
    return complex_modulus(m.E0, m.E_alpha, m.E_beta, m.tau, m.alpha, m.beta, 2 * np.pi * f)


def recurrence_2x2(E, omega, N):
    """MODEL.md section 4: r_1 = 1/(2x), r_n = 1/(2x - r_{n-1}).

    D11 = k(1 - r_N), D12 = -k prod r.
    """
    k = (N + 1) * A * E / H
    x = 1 - (RHO * A * H / N) * omega**2 / (2 * k)
    r = 1 / (2 * x)
    prod = r
    for _ in range(N - 1):
        r = 1 / (2 * x - r)
        prod *= r
    return k * (1 - r), -k * prod


@pytest.mark.parametrize("N", [1, 2, 7, 80, 400])
def test_chain_closed_form_matches_recurrence(N):
    for f in [0.1, 10.0, 900.0, 1400.0, 3000.0, 2e4, 2e5]:
        E = modulus(f)
        D11, D12, _ = chain_2x2(A, H, RHO, E, 2 * np.pi * f, N)
        r11, r12 = recurrence_2x2(cc.to_complex(E), 2 * np.pi * f, N)
        assert cc.to_complex(D11) == pytest.approx(r11, rel=1e-10, abs=1e-300)
        assert cc.to_complex(D12) == pytest.approx(r12, rel=1e-9, abs=1e-12 * abs(r11))


def test_chain_thousands_above_cutoff_is_finite_and_exact():
    # N = 4000, far above the cut-off of the chain (evanescent waves, D12 -> 0)
    N = 4000
    for f in [5e3, 1e6, 5e7]:
        E = modulus(f)
        D11, D12, _ = chain_2x2(A, H, RHO, E, 2 * np.pi * f, N)
        d11, d12 = cc.to_complex(D11), cc.to_complex(D12)
        assert np.isfinite(d11) and np.isfinite(d12)
        r11, r12 = recurrence_2x2(cc.to_complex(E), 2 * np.pi * f, N)
        assert d11 == pytest.approx(r11, rel=1e-9)
        assert abs(d12 - r12) <= 1e-9 * abs(d11)


def test_static_limit_all_models():
    # the modulus tends to E0 (slowly: the fractional terms go as (w tau)^alpha)
    assert modulus(1e-12)[0] == pytest.approx(MAT.E0, rel=1e-3)
    # chain and rod tend to the massless spring A E(w)/h: the inertia goes as (w/w_1)^2
    f = 1e-3
    E = modulus(f)
    k = cc.to_complex(spring_2x2(A, H, E)[0])
    for D11, D12, _ in (chain_2x2(A, H, RHO, E, 2 * np.pi * f, 80),
                     rod_2x2(A, H, RHO, E, 2 * np.pi * f)):
        assert cc.to_complex(D11) == pytest.approx(k, rel=1e-9)
        assert cc.to_complex(D12) == pytest.approx(-k, rel=1e-9)
    # the mass line: D11 + D12 -> -m_e w^2 / 2 per end as w -> 0 (rigid body, half the mass each)
    f = 1.0
    w = 2 * np.pi * f
    E = (MAT.E0, 0.0)
    for D11, D12, _ in (chain_2x2(A, H, RHO, E, w, 80), rod_2x2(A, H, RHO, E, w)):
        s = cc.to_complex(D11) + cc.to_complex(D12)
        assert s.real == pytest.approx(-RHO * A * H * w**2 / 2, rel=1e-4)


def test_chain_n0_is_spring():
    E = modulus(100.0)
    c = chain_2x2(A, H, RHO, E, 2 * np.pi * 100, 0)
    s = spring_2x2(A, H, E)
    assert cc.to_complex(c[0]) == cc.to_complex(s[0])
    assert cc.to_complex(c[1]) == cc.to_complex(s[1])


def _order(Ns, errs):
    return -np.polyfit(np.log(Ns), np.log(errs), 1)[0]


def test_chain_converges_to_rod_at_the_predicted_rate():
    """The paper's chain (m = m_e/N on N interior nodes, k = (N+1)AE/h) carries a mass
    density rho A (1 + 1/N) on its cells and no mass at its ends: its error against
    the rod is first order in 1/N (e.g. its first clamped resonance is
    pi c/h sqrt(N/(N+1)) against pi c/h). Lumping consistently (m_e/(N+1) per
    interior node, half of that at each end) makes the same chain second order."""
    f = 600.0          # well below the first internal resonance (~1.4 kHz)
    w = 2 * np.pi * f
    E = modulus(f)
    rod11, rod12, _ = (cc.to_complex(d) for d in rod_2x2(A, H, RHO, E, w))
    Ns = np.array([80, 160, 320, 640])     # the asymptotic range (local orders 0.98 .. 0.998)
    err11, err12, err_c = [], [], []
    for n in Ns:
        D11, D12, _ = (cc.to_complex(d) for d in chain_2x2(A, H, RHO, E, w, int(n)))
        err11.append(abs(D11 - rod11))
        err12.append(abs(D12 - rod12))
        # consistent lumping: rho scaled so m = rho A h/(N+1), plus half a cell mass per end
        C11 = cc.to_complex(chain_2x2(A, H, RHO * n / (n + 1), E, w, int(n))[0])
        err_c.append(abs(C11 - RHO * A * H / (2 * (n + 1)) * w**2 - rod11))
    assert _order(Ns, err11) == pytest.approx(1.0, abs=0.03)
    assert _order(Ns, err12) == pytest.approx(1.0, abs=0.03)
    assert _order(Ns, err_c) == pytest.approx(2.0, abs=0.03)
    # the first clamped resonance: N/(N+1) law, exactly as predicted
    c = np.sqrt(MAT.E0 / RHO)
    for n in (10, 80, 640):
        k = (n + 1) * A * MAT.E0 / H
        w1 = 2 * np.sqrt(k / (RHO * A * H / n)) * np.sin(np.pi / (2 * (n + 1)))
        pred = np.pi * c / H * np.sqrt(n / (n + 1)) * np.sinc(1 / (2 * (n + 1)))
        assert w1 == pytest.approx(pred, rel=1e-12)


@pytest.mark.parametrize("N", [1, 3, 12])
def test_clamped_chain_resonances(N):
    """Real modulus: the interior of a chain clamped at both ends resonates at
    w_n = 2 sqrt(k/m) sin(n pi / (2 (N + 1))), where 1/D12 = -U_N(x)/k vanishes."""
    E0 = MAT.E0
    k = (N + 1) * A * E0 / H
    mb = RHO * A * H / N
    wn = 2 * np.sqrt(k / mb) * np.sin(np.arange(1, N + 1) * np.pi / (2 * (N + 1)))
    # independent check of the formula: eigenvalues of the clamped tridiagonal chain
    T = (2 * np.eye(N) - np.eye(N, k=1) - np.eye(N, k=-1)) * k / mb
    assert np.sort(np.sqrt(np.linalg.eigvalsh(T))) == pytest.approx(wn, rel=1e-10)

    def u_n(w):   # U_N(x(w)) = -k / D12
        return -k * cc.to_complex(cc.inv(chain_2x2(A, H, RHO, (E0, 0.0), w, N)[1]))

    mids = 0.5 * (np.concatenate([[0.0], wn[:-1]]) + wn)
    typical = np.median([abs(u_n(w)) for w in mids])
    for w in wn:
        lo, hi = u_n(w * (1 - 1e-9)), u_n(w * (1 + 1e-9))
        assert abs(lo) < 1e-6 * typical and abs(hi) < 1e-6 * typical   # a root of U_N
        assert np.sign(lo.real) != np.sign(hi.real)                     # crossed there


def test_chain_profile_matches_dense_solve():
    N, f = 9, 2500.0
    w = 2 * np.pi * f
    E = modulus(f)
    Ez = cc.to_complex(E)
    k = (N + 1) * A * Ez / H
    mb = RHO * A * H / N
    qP, qS = 1.0 + 0.5j, -0.3 + 0.2j
    K = (2 * np.eye(N) - np.eye(N, k=1) - np.eye(N, k=-1)) * k - mb * w**2 * np.eye(N)
    b = np.zeros(N, complex)
    b[0], b[-1] = k * qP, k * qS
    z = np.linalg.solve(K, b)
    got = [cc.to_complex(chain_profile(A, H, RHO, E, w, N, (qP.real, qP.imag),
                                       (qS.real, qS.imag), j)) for j in range(1, N + 1)]
    assert np.array(got) == pytest.approx(z, rel=1e-11)


@pytest.mark.parametrize("which", ["spring", "chain", "rod"])
def test_blocks_are_passive(which):
    """The dissipated power w/2 q^H Im(D) q >= 0 for every end motion q: Im D is PSD."""
    for f in np.logspace(-1, 4.5, 60):
        w = 2 * np.pi * f
        E = modulus(f)
        if which == "spring":
            D11, D12, _ = spring_2x2(A, H, E)
        elif which == "chain":
            D11, D12, _ = chain_2x2(A, H, RHO, E, w, 80)
        else:
            D11, D12, _ = rod_2x2(A, H, RHO, E, w)
        d11, d12 = cc.to_complex(D11), cc.to_complex(D12)
        ev = np.linalg.eigvalsh(np.array([[d11.imag, d12.imag], [d12.imag, d11.imag]]))
        assert ev.min() >= -1e-12 * abs(d11)


def test_modulus_is_passive_and_fractional():
    f = np.logspace(-2, 5, 50)
    re, im = modulus(f)
    assert np.all(re > 0) and np.all(im >= 0)
    # against the definition with numpy's principal complex power
    w = 2 * np.pi * f
    ref = (MAT.E0 + MAT.E_alpha * (1j * w * MAT.tau) ** MAT.alpha
           + MAT.E_beta * (1j * w * MAT.tau) ** MAT.beta)
    assert re + 1j * im == pytest.approx(ref, rel=1e-13)
    # MODEL.md: loss factor about 0.08 at 1 Hz and 0.3 at 1 kHz, |E| about 2x
    r1, i1 = modulus(1.0)
    r2, i2 = modulus(1000.0)
    assert i1 / r1 == pytest.approx(0.08, abs=0.01)
    assert i2 / r2 == pytest.approx(0.30, abs=0.01)
    assert np.hypot(r2, i2) / np.hypot(r1, i1) == pytest.approx(2.2, abs=0.3)


@pytest.mark.parametrize("N", [1, 5, 80, 2000])
def test_inertia_sum_is_exact(N):
    """D11 + D12 computed without cancellation: equal to the sum where the sum is not
    small, and -m_e w^2/2 (1 + O(w^2)) at low frequency where the sum cancels."""
    m_e = RHO * A * H
    for f in [300.0, 2000.0, 2e4]:
        w = 2 * np.pi * f
        E = modulus(f)
        for D in (chain_2x2(A, H, RHO, E, w, N), rod_2x2(A, H, RHO, E, w)):
            d11, d12, ds = (cc.to_complex(d) for d in D)
            assert ds == pytest.approx(d11 + d12, rel=1e-8, abs=1e-10 * abs(d11))
    for f in [1e-3, 1e-1]:
        w = 2 * np.pi * f
        E = modulus(f)
        for D in (chain_2x2(A, H, RHO, E, w, N), rod_2x2(A, H, RHO, E, w)):
            ds = cc.to_complex(D[2])
            assert ds == pytest.approx(-m_e * w**2 / 2, rel=1e-6)
    assert spring_2x2(A, H, modulus(1.0))[2] == (0.0, 0.0)
