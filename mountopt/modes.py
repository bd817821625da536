"""Complex modes of the assembled system, mount internal DOFs included.

:func:`assemble_system` builds, from MODEL.md sections 1, 2 and 4, the mass
matrix M, the viscous damping matrix C (suspension and tyre dampers) and the
stiffness K(ω) of all DOFs: the 8 rigid DOFs of :data:`mountopt.model.DOFS`,
then the internal DOFs of every mount, in vehicle order: the masses
z_1 … z_N of a ``chain`` (z_1 next to the powertrain), none for a
``spring``. The mounts enter K(ω) through the complex modulus E(ω) of
:func:`mountopt.material.complex_modulus`, so K is complex and depends on
frequency: K(ω) = K_s + Σ_i E_i(ω)·G_i, with K_s the real stiffness of the
suspension, tyres and swing arm and G_i the stiffness of mount i per unit
modulus (A/h for a spring, (N + 1)·A/h per element for a chain).

:func:`modes` solves, for each mode, the quadratic eigenproblem

    (λ²M + λC + K(ω*))·φ = 0,    ω* = Im λ,

consistently with the mode's own frequency: it evaluates E at the current
ω*, solves for the eigenpair of the tracked mode at that fixed K, sets
ω* = Im λ and repeats until ω* changes by less than a relative tolerance.
The free vibration is φ·e^{λt}; the physical eigenvalues are those with
Im λ > 0 (with a complex, passive K the other half have Re λ > 0 and are the
mirror branch of the e^{iωt} convention, not motions). Each mode is labelled
by the group of DOFs holding the largest share of its kinetic energy,
Re(φ̄_i·(Mφ)_i) / φᴴMφ (M_ii·|φ_i|² for the diagonal mass of chains).

A ``rod`` mount has infinitely many internal modes. It is represented
exactly by its two end DOFs, its first ``rod_modes`` clamped-clamped modes
η_n (shape sin(nπξ/h)) as internal DOFs with the consistent Ritz mass and
stiffness, and the exact remainder
Δ(λ) = D_rod(λ) − D_Ritz(λ) on its ends, D_rod the exact end dynamic
stiffness of MODEL.md section 4 continued to λ = iω. Δ has no pole below
the first clamped mode left out, so the modes below it are exact roots of
the nonlinear eigenproblem (λ²M + λC + K(ω*) + Δ(λ))·φ = 0, solved by the
same iteration (Newton on the Rayleigh functional).
"""

from __future__ import annotations

import cmath
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .material import complex_modulus
from .model import DOFS, PlanarModel
from .params import Material, ParameterError, Vehicle

__all__ = ["RIGID_LABELS", "ModalSystem", "Mode", "ModalResult", "assemble_system", "modes",
           "plot_modes"]

RIGID_LABELS = {"y": "sprung bounce", "theta": "sprung pitch", "y_f": "front hop",
                "x_r": "swing-arm axial (x_r)", "y_r": "rear hop", "x_p": "powertrain x",
                "y_p": "powertrain y", "gamma": "powertrain pitch"}
"""Label of the mode dominated by each rigid DOF."""

_I = {d: i for i, d in enumerate(DOFS)}
_SHARED = 0.25   # second mount's energy share above which an internal mode is labelled shared


# --------------------------------------------------------------------------- assembly


def _modulus(mat: Material, omega: float) -> complex:
    re, im = complex_modulus(mat.E0, mat.E_alpha, mat.E_beta, mat.tau, mat.alpha, mat.beta,
                             omega)
    return complex(float(re), float(im))


@dataclass(frozen=True)
class ModalSystem:
    """M, C and K(ω) = K_s + Σ_i E_i(ω)·G_i of all DOFs [SI] (+ the rods' remainder).

    Attributes
    ----------
    dofs : tuple of str
        DOF names: the 8 of :data:`mountopt.model.DOFS`, then
        ``"<mount>.z<j>"`` for chain masses and ``"<mount>.eta<n>"`` for
        the clamped-mode amplitudes of rods.
    M : scipy.sparse.csr_matrix
        Mass matrix [kg, kg m²]: diagonal with chains; a rod adds its Ritz
        mass, coupling its ends and its η.
    C : scipy.sparse.csr_matrix
        Viscous damping of suspension and tyres [N s/m].
    K_s : scipy.sparse.csr_matrix
        Real stiffness of suspension, tyres and swing arm [N/m].
    G : dict of str to scipy.sparse.csr_matrix
        Per mount, its stiffness per unit modulus [m] (K gets E_i(ω)·G_i).
    materials : dict of str to Material
        Per mount, its material.
    internal : dict of str to numpy.ndarray
        Per mount, the indices of its internal DOFs: chain masses z_j, rod
        clamped-mode amplitudes η_n (``"<mount>.eta<n>"``), none for a spring.
    mounts : dict of str to (str, int)
        Per mount, its representation and N (for a rod, its number of η).
    rods : dict of str to Mount
        The rod mounts, whose exact remainder :meth:`rod_remainder` adds.
    ends : dict of str to (numpy.ndarray, numpy.ndarray)
        Per mount, the projection rows t_P, t_S of its ends on its axis.
    """

    dofs: tuple[str, ...]
    M: sp.csr_matrix
    C: sp.csr_matrix
    K_s: sp.csr_matrix
    G: dict[str, sp.csr_matrix]
    materials: dict[str, Material]
    internal: dict[str, np.ndarray]
    mounts: dict[str, tuple[str, int]]
    rods: dict[str, Any] = field(default_factory=dict)
    ends: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Number of DOFs."""
        return len(self.dofs)

    def K(self, f_hz: float) -> sp.csr_matrix:
        """Complex stiffness K(ω) at ``f_hz`` [Hz] (mounts at E(2π·f_hz))."""
        return self.K_omega(2 * math.pi * float(f_hz))

    def K_omega(self, omega: float) -> sp.csr_matrix:
        """Complex stiffness K(ω) at angular frequency ``omega`` [rad/s]."""
        K = self.K_s.astype(complex)
        for name, G in self.G.items():
            K = K + _modulus(self.materials[name], omega) * G
        return K.tocsr()

    def dynamic_stiffness(self, f_hz: float) -> np.ndarray:
        """Dense K(ω) + iωC − ω²M (+ Δ(iω) of the rods) at ``f_hz`` [Hz]."""
        w = 2 * math.pi * float(f_hz)
        T = (self.K_omega(w) + 1j * w * self.C - w * w * self.M).toarray()
        if self.rods:
            T = T + self.rod_remainder(1j * w, w).toarray()
        return T

    def rod_remainder(self, lam: complex, omega: float) -> sp.csr_matrix:
        """Σ over rods of Δ(λ) = D_rod(λ) − D_Ritz(λ) on their ends, E at ``omega`` [rad/s].

        Exact rod: u = λh·sqrt(ρ/E), D11 = (AE/h)·u·coth u, D12 = −(AE/h)·u/sinh u.
        Ritz model (end shapes 1 − ξ/h, ξ/h and the kept sin(nπξ/h)), condensed:
        D_R = λ²M_ee + E·K_ee − λ⁴·Σ_n m_n m_nᵀ/(λ²m_e/2 + E(A/h)(nπ)²/2), with
        M_ee = m_e[[1/3, 1/6], [1/6, 1/3]], K_ee = (A/h)[[1, −1], [−1, 1]],
        m_n = (m_e/(nπ))·(1, (−1)^(n+1)). It acts on the rigid DOFs only.
        """
        return _embed(_RodRemainder(self, omega)(lam), self.n)


class _RodRemainder:
    """Δ(λ) of all rods with the moduli frozen at ω: ``self(λ)`` is its 8×8 block.

    Per rod, (Δ11, Δ12) = exact minus condensed Ritz end stiffness
    (:meth:`ModalSystem.rod_remainder`).
    """

    def __init__(self, sys: ModalSystem, omega: float) -> None:
        self.rods = []
        for name, mt in sys.rods.items():
            tP, tS = sys.ends[name]
            E = _modulus(mt.material, omega)
            nk = sys.mounts[name][1]
            npi2 = (math.pi * np.arange(1, nk + 1)) ** 2
            sign = np.where(np.arange(1, nk + 1) % 2 == 1, 1.0, -1.0)
            self.rods.append(dict(
                me=mt.mass, k0=mt.area * E / mt.h, c=mt.h * cmath.sqrt(mt.material.rho / E),
                npi2=npi2, w0=mt.mass**2 / npi2, ws=sign * mt.mass**2 / npi2,
                tP=tP[:8], tS=tS[:8]))

    @staticmethod
    def _d(r: dict[str, Any], lam: complex) -> tuple[complex, complex]:
        u = lam * r["c"]
        me, k0 = r["me"], r["k0"]
        den = 1.0 / (lam * lam * me / 2 + k0 * r["npi2"] / 2)
        l4 = lam**4
        r11 = lam * lam * me / 3 + k0 - l4 * complex(r["w0"] @ den)
        r12 = lam * lam * me / 6 - k0 - l4 * complex(r["ws"] @ den)
        return k0 * u / cmath.tanh(u) - r11, -k0 * u / cmath.sinh(u) - r12

    def __call__(self, lam: complex) -> np.ndarray:
        out = np.zeros((8, 8), dtype=complex)
        for r in self.rods:
            d11, d12 = self._d(r, lam)
            tP, tS = r["tP"], r["tS"]
            out += d11 * (np.outer(tP, tP) + np.outer(tS, tS)) \
                + d12 * (np.outer(tP, tS) + np.outer(tS, tP))
        return out

    def form(self, lam: complex, x8: np.ndarray) -> complex:
        """x8ᵀ·Δ(λ)·x8 (unconjugated) from the end displacements."""
        total = 0j
        for r in self.rods:
            d11, d12 = self._d(r, lam)
            qP, qS = complex(r["tP"] @ x8), complex(r["tS"] @ x8)
            total += d11 * (qP * qP + qS * qS) + 2 * d12 * qP * qS
        return total


def _embed(block: np.ndarray, n: int) -> sp.csr_matrix:
    """An n×n sparse matrix with ``block`` in its top-left corner."""
    r, c = np.nonzero(block)
    return sp.csr_matrix((block[r, c], (r, c)), shape=(n, n))


def _reps_models(reps: dict[str, tuple[str, int]]) -> dict[str, str]:
    """Mount representation by name, from a ``{name: (representation, N)}`` dict."""
    return {k: rep for k, (rep, _) in reps.items()}


def _reps_n(reps: dict[str, tuple[str, int]]) -> dict[str, int]:
    """N by name, from a ``{name: (representation, N)}`` dict."""
    return {k: N for k, (_, N) in reps.items()}


def _mounts_of(vehicle_or_model: Any, mount_model: Any, n_elements: Any
               ) -> tuple[Vehicle, dict[str, tuple[str, int]]]:
    if isinstance(vehicle_or_model, PlanarModel):
        if mount_model is not None or n_elements is not None:
            model = PlanarModel(vehicle_or_model.vehicle,
                                mount_model="chain" if mount_model is None else mount_model,
                                n_elements=80 if n_elements is None else n_elements)
            return model.vehicle, dict(model.mounts)
        return vehicle_or_model.vehicle, dict(vehicle_or_model.mounts)
    if not isinstance(vehicle_or_model, Vehicle):
        raise ParameterError(f"expected a Vehicle or a PlanarModel; got {vehicle_or_model!r}.")
    # PlanarModel validates the options the same way as for frequency responses.
    model = PlanarModel(vehicle_or_model, mount_model="chain" if mount_model is None
                        else mount_model, n_elements=80 if n_elements is None else n_elements)
    return vehicle_or_model, dict(model.mounts)


class _Builder:
    """Triplet lists of a symmetric matrix; links add k·(t1 − t2)(t1 − t2)ᵀ."""

    def __init__(self) -> None:
        self.rows: list[int] = []
        self.cols: list[int] = []
        self.vals: list[float] = []

    def link(self, t1: dict[int, float], t2: dict[int, float], k: float) -> None:
        d: dict[int, float] = dict(t1)
        for i, c in t2.items():
            d[i] = d.get(i, 0.0) - c
        for i, ci in d.items():
            for j, cj in d.items():
                self.rows.append(i)
                self.cols.append(j)
                self.vals.append(k * ci * cj)

    def pair(self, t1: dict[int, float], t2: dict[int, float], a11: float, a12: float,
             a22: float) -> None:
        """Add a11·t1t1ᵀ + a12·(t1t2ᵀ + t2t1ᵀ) + a22·t2t2ᵀ."""
        for ta, tb, c in ((t1, t1, a11), (t1, t2, a12), (t2, t1, a12), (t2, t2, a22)):
            for i, ci in ta.items():
                for j, cj in tb.items():
                    self.rows.append(i)
                    self.cols.append(j)
                    self.vals.append(c * ci * cj)

    def cross(self, t: dict[int, float], i: int, c: float) -> None:
        """Add c·(t e_iᵀ + e_i tᵀ)."""
        for j, cj in t.items():
            self.rows += [i, j]
            self.cols += [j, i]
            self.vals += [c * cj, c * cj]

    def matrix(self, n: int) -> sp.csr_matrix:
        return sp.coo_matrix((self.vals, (self.rows, self.cols)), shape=(n, n)).tocsr()


def assemble_system(vehicle_or_model: Vehicle | PlanarModel, mount_model: Any = None,
                    n_elements: Any = None, rod_modes: int = 6) -> ModalSystem:
    """Assemble M, C and K(ω) of all DOFs, mount internal DOFs included.

    Parameters
    ----------
    vehicle_or_model : Vehicle or PlanarModel
        The vehicle; a model brings its own mount representations and N.
    mount_model : {"chain", "spring", "rod"} or dict, optional
        Mount representation, for all mounts or by name (default ``"chain"``,
        or the model's).
    n_elements : int or dict, optional
        N of each chain mount (default 80, or the model's).
    rod_modes : int
        Clamped-clamped modes η_n kept as DOFs of each rod mount (>= 1); the
        rest is the exact remainder :meth:`ModalSystem.rod_remainder`.

    Returns
    -------
    ModalSystem
    """
    if isinstance(rod_modes, bool) or not isinstance(rod_modes, int) or rod_modes < 1:
        raise ParameterError(f"rod_modes must be an integer >= 1; got {rod_modes!r}.")
    vehicle, mounts = _mounts_of(vehicle_or_model, mount_model, n_elements)
    mounts = {k: (rep, rod_modes if rep == "rod" else N) for k, (rep, N) in mounts.items()}
    dofs = list(DOFS)
    internal: dict[str, np.ndarray] = {}
    for name, (rep, N) in mounts.items():
        n0 = len(dofs)
        internal[name] = np.arange(n0, n0 + (0 if rep == "spring" else N))
        sym = "eta" if rep == "rod" else "z"
        dofs += [f"{name}.{sym}{j}" for j in range(1, len(internal[name]) + 1)]
    n = len(dofs)
    v = vehicle
    Mb, Ks, Cb = _Builder(), _Builder(), _Builder()
    for i, mi in enumerate((v.m, v.I, v.m_f, v.m_r, v.m_r, v.m_p, v.m_p, v.I_p)):
        Mb.link({i: 1.0}, {}, mi)
    # Suspensions (vertical): sprung point at x = p − b (front), −b (rear) to the axle.
    for a, axle, k, c in ((v.p - v.b, "y_f", v.k_f, v.c_f), (-v.b, "y_r", v.k_r, v.c_r)):
        t_s = {_I["y"]: 1.0, _I["theta"]: a}
        Ks.link(t_s, {_I[axle]: 1.0}, k)
        Cb.link(t_s, {_I[axle]: 1.0}, c)
    # Tyres: axle to the (fixed) road.
    for axle, k, c in (("y_f", v.k_pf, v.c_pf), ("y_r", v.k_pr, v.c_pr)):
        Ks.link({_I[axle]: 1.0}, {}, k)
        Cb.link({_I[axle]: 1.0}, {}, c)
    # Swing arm: rear axle to the pivot (−x_sa, −y_sa) on the powertrain, along φ.
    cf, sf = math.cos(v.phi), math.sin(v.phi)
    Ks.link({_I["x_r"]: cf, _I["y_r"]: sf},
            {_I["x_p"]: cf, _I["y_p"]: sf, _I["gamma"]: v.y_sa * cf - v.x_sa * sf}, v.k_sa)
    G: dict[str, sp.csr_matrix] = {}
    materials: dict[str, Material] = {}
    rods: dict[str, Any] = {}
    ends: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for mt in vehicle.mounts:
        rep, N = mounts[mt.name]
        ex, ey = mt.direction
        a, b = mt.on_powertrain.x, mt.on_powertrain.y
        aS, bS = mt.on_frame.x, mt.on_frame.y
        tP = {_I["x_p"]: ex, _I["y_p"]: ey, _I["gamma"]: a * ey - b * ex}
        tS = {_I["y"]: ey, _I["theta"]: aS * ey - bS * ex}
        gb = _Builder()
        idx = internal[mt.name]
        if rep == "chain" and N > 0:
            nodes = [tP] + [{int(i): 1.0} for i in idx] + [tS]
            for j in range(len(nodes) - 1):
                gb.link(nodes[j], nodes[j + 1], (N + 1) * mt.area / mt.h)
            for i in idx:
                Mb.link({int(i): 1.0}, {}, mt.mass / N)
        else:
            gb.link(tP, tS, mt.area / mt.h)
        if rep == "rod":
            # Ritz mass of the end shapes and the clamped modes; modal stiffness.
            me = mt.mass
            Mb.pair(tP, tS, me / 3, me / 6, me / 3)
            for j, i in enumerate(idx, start=1):
                c_P, c_S = me / (j * math.pi), me / (j * math.pi) * (-1.0) ** (j + 1)
                Mb.link({int(i): 1.0}, {}, me / 2)
                Mb.cross(tP, int(i), c_P)
                Mb.cross(tS, int(i), c_S)
                gb.link({int(i): 1.0}, {}, mt.area / mt.h * (j * math.pi) ** 2 / 2)
            rods[mt.name] = mt
        G[mt.name] = gb.matrix(n)
        materials[mt.name] = mt.material
        ends[mt.name] = (_dense(tP, n), _dense(tS, n))
    return ModalSystem(dofs=tuple(dofs), M=Mb.matrix(n), C=Cb.matrix(n), K_s=Ks.matrix(n),
                       G=G, materials=materials, internal=internal, mounts=mounts,
                       rods=rods, ends=ends)


def _dense(t: dict[int, float], n: int) -> np.ndarray:
    out = np.zeros(n)
    for i, c in t.items():
        out[i] += c
    return out


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class Mode:
    """One complex mode, consistent with its own frequency.

    Attributes
    ----------
    eigenvalue : complex
        λ [1/s]; the motion is φ·e^{λt}, Im λ > 0.
    frequency : float
        Natural frequency |λ|/2π [Hz].
    damped_frequency : float
        Im λ/2π [Hz], the frequency at which E was evaluated (ω* = Im λ).
    damping_ratio : float
        ζ = −Re λ/|λ| [-].
    label : str
        The group of DOFs with the largest kinetic-energy share
        (:data:`RIGID_LABELS`, or ``"mount internal <n> of mount <name>"``,
        n the number of half-waves along the mount; ``"mount internal <n>
        of mounts <a> + <b>"`` when a second mount holds >= 25 % of the
        energy, as identical mounts coupled through the bodies do).
    energy : dict of str to float
        Kinetic-energy share of each group, summing to 1 (rigid groups by
        label, internal DOFs as ``"mount <name>"``).
    shape : numpy.ndarray
        Complex mode shape over :attr:`ModalSystem.dofs`, scaled so the DOF
        with the largest kinetic energy is 1 [m or rad per unit].
    iterations : int
        Frequency iterations used.
    converged : bool
        Whether ω* met the tolerance.
    """

    eigenvalue: complex
    frequency: float
    damped_frequency: float
    damping_ratio: float
    label: str
    energy: dict[str, float]
    shape: np.ndarray
    iterations: int
    converged: bool

    @property
    def dominant_share(self) -> float:
        """Kinetic-energy share of the dominant group [-]."""
        return max(self.energy.values())

    def secondary(self) -> tuple[str, float]:
        """The group with the second largest kinetic-energy share, and its share."""
        items = sorted(self.energy.items(), key=lambda kv: -kv[1])
        return items[1] if len(items) > 1 else ("", 0.0)


@dataclass(frozen=True)
class ModalResult:
    """The modes of :func:`modes`, by increasing natural frequency.

    Attributes
    ----------
    modes : tuple of Mode
        The modes.
    dofs : tuple of str
        The DOF names of the shapes.
    mounts : dict of str to (str, int)
        Mount representation and N.
    f_max : float or None
        The frequency limit asked for [Hz].
    """

    modes: tuple[Mode, ...]
    dofs: tuple[str, ...]
    mounts: dict[str, tuple[str, int]]
    f_max: float | None = None

    def __len__(self) -> int:
        return len(self.modes)

    def __iter__(self) -> Iterator[Mode]:
        return iter(self.modes)

    def __getitem__(self, i: int) -> Mode:
        return self.modes[i]

    @property
    def frequencies(self) -> np.ndarray:
        """Natural frequencies |λ|/2π [Hz]."""
        return np.array([m.frequency for m in self.modes])

    @property
    def damping_ratios(self) -> np.ndarray:
        """Damping ratios ζ [-]."""
        return np.array([m.damping_ratio for m in self.modes])

    @property
    def labels(self) -> list[str]:
        """Mode labels."""
        return [m.label for m in self.modes]

    def find(self, label: str) -> list[Mode]:
        """The modes whose label starts with ``label`` (e.g. ``"front hop"``)."""
        return [m for m in self.modes if m.label.startswith(label)]

    def table(self) -> str:
        """Plain-text table: natural and damped frequency, ζ, label, energy shares."""
        lim = "" if self.f_max is None else f", up to {self.f_max:g} Hz"
        reps = sorted({f"{rep} N={N}" if rep == "chain" else rep
                       for rep, N in self.mounts.values()})
        labels = [f"{m.label} ({100 * m.dominant_share:.0f} %)" for m in self.modes]
        nexts = [f"{g} ({100 * s:.0f} %)" for g, s in (m.secondary() for m in self.modes)]
        w = max([len(x) for x in labels] + [16])
        lines = [f"Modes ({len(self.modes)}{lim}; mounts: {', '.join(reps)}; "
                 "E at each mode's own frequency Im(lambda))",
                 f"{'#':>3} {'f_n [Hz]':>10} {'f_d [Hz]':>10} {'zeta':>7}  "
                 f"{'label (KE share)':<{w}}  next (KE share)"]
        for k, (m, lab, nxt) in enumerate(zip(self.modes, labels, nexts, strict=True), 1):
            mark = "" if m.converged else "  (not converged)"
            lines.append(f"{k:>3} {m.frequency:>10.4g} {m.damped_frequency:>10.4g} "
                         f"{m.damping_ratio:>7.4f}  {lab:<{w}}  {nxt}{mark}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()

    def plot(self, ax: Any = None) -> Any:
        """Damping ratio against frequency; see :func:`plot_modes`."""
        return plot_modes(self, ax=ax)


# --------------------------------------------------------------------------- solver


def _mac(M: sp.csr_matrix, x: np.ndarray, y: np.ndarray) -> float:
    """Mass-weighted modal assurance |xᴴMy|²/((xᴴMx)(yᴴMy))."""
    My = M @ y
    return float(abs(x.conj() @ My) ** 2
                 / (np.real(x.conj() @ (M @ x)) * np.real(y.conj() @ My)))




def _rayleigh(sys: ModalSystem, K: sp.csr_matrix, x: np.ndarray, near: complex,
              extra: _RodRemainder | None) -> complex:
    """Root nearest ``near`` of f(λ) = xᵀT(λ)x, T = λ²M + λC + K (+ Δ(λ)).

    Unconjugated: T is complex symmetric, so the left eigenvector is the right
    one. Closed form without Δ; with Δ, Newton from the closed-form root.
    """
    a, b, c = x @ (sys.M @ x), x @ (sys.C @ x), x @ (K @ x)
    x8 = x[:8]

    def g(lam: complex) -> complex:
        return 0.0 if extra is None else extra.form(lam, x8)

    c0 = c + g(near)
    disc = np.sqrt(b * b - 4 * a * c0 + 0j)
    lam = complex(min(((-b + disc) / (2 * a), (-b - disc) / (2 * a)),
                      key=lambda r: abs(r - near)))
    if extra is None:
        return lam
    for _ in range(30):
        h = 1e-6 * abs(lam)
        f = a * lam * lam + b * lam + c + g(lam)
        df = 2 * a * lam + b + (g(lam + h) - g(lam - h)) / (2 * h)
        step = f / df
        lam = complex(lam - step)
        if abs(step) <= 4e-16 * abs(lam):
            break
    return lam


def _T(sys: ModalSystem, K: sp.csr_matrix, lam: complex, extra: _RodRemainder | None
       ) -> sp.csr_matrix:
    T = lam * lam * sys.M + lam * sys.C + K
    return T if extra is None else T + _embed(extra(lam), sys.n)


def _dT(sys: ModalSystem, lam: complex, extra: _RodRemainder | None) -> sp.csr_matrix:
    """dT/dλ (the remainder by a central difference: it only sets the convergence rate)."""
    d = 2 * lam * sys.M + sys.C
    if extra is None:
        return d
    h = 1e-6 * abs(lam)
    return d + _embed((extra(lam + h) - extra(lam - h)) / (2 * h), sys.n)


def _rqi(sys: ModalSystem, K: sp.csr_matrix, lam: complex, x: np.ndarray,
         extra: _RodRemainder | None = None, steps: int = 6) -> tuple[complex, np.ndarray]:
    """Rayleigh-functional inverse iteration for T(λ)φ = 0 at fixed K (and E in Δ).

    x ← T(λ)⁻¹T'(λ)x, λ ← the Rayleigh functional of x; converges to the
    eigenpair whose vector is nearest the start (locally cubic).
    """
    lam = _rayleigh(sys, K, x, lam, extra)
    for _ in range(steps):
        try:
            u = spla.splu(_T(sys, K, lam, extra).tocsc()).solve(_dT(sys, lam, extra) @ x)
        except RuntimeError:        # T(λ) exactly singular: λ is the eigenvalue
            break
        if not np.all(np.isfinite(u)):
            break
        x = u / np.linalg.norm(u)
        lam_new = _rayleigh(sys, K, x, lam, extra)
        done = abs(lam_new - lam) <= 1e-14 * abs(lam_new)
        lam = lam_new
        if done:
            break
    return lam, x


def _track(sys: ModalSystem, lam: complex, x: np.ndarray, omega0: float, tol: float,
           max_iter: int, max_step: float = 1.25) -> tuple[complex, np.ndarray, int, bool]:
    """Iterate one mode to self-consistency ω* = Im λ (see the module docstring).

    The moduli start at ``omega0``, where (λ, x) is an eigenpair (of the
    problem without the rod remainder). ω* moves towards Im λ by at most a
    factor ``max_step`` per iteration (a continuation that keeps the tracked
    vector in its mode; a step whose vector loses its modal assurance is
    halved), then iterates ω* = Im λ.
    """
    omega = omega0
    for it in range(1, max_iter + 1):
        if lam.imag <= 0:
            return lam, x, it, False
        step = min(max(lam.imag / omega, 1 / max_step), max_step)
        for _ in range(8):
            w = omega * step
            extra = _RodRemainder(sys, w) if sys.rods else None
            lam_new, x_new = _rqi(sys, sys.K_omega(w), lam, x, extra)
            if step == 1.0 or _mac(sys.M, x, x_new) > 0.8:
                break
            step = math.sqrt(step)
            if abs(step - 1) < 1e-3:
                step = 1.0
        done = abs(lam_new.imag - w) <= tol * abs(lam_new)
        lam, x, omega = lam_new, x_new, w
        if done:
            return lam, x, it, True
    return lam, x, max_iter, False


def _undamped(sys: ModalSystem, omega: float, omega_max: float | None
              ) -> tuple[np.ndarray, np.ndarray]:
    """Undamped modes (ω², mass-normalised Φ) of Re K(ω) and M, up to ``omega_max``."""
    Kr = sys.K_omega(omega).real.toarray()
    Kr = 0.5 * (Kr + Kr.T)
    M = sys.M.toarray()
    sub = None if omega_max is None else (-np.inf, omega_max**2)
    return sla.eigh(Kr, M, subset_by_value=sub)


def _reduced_modes(sys: ModalSystem, omega: float, omega_max: float | None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Complex modes with E at ``omega``, in the basis of the undamped modes up to omega_max.

    Returns eigenvalues λ (2m) and the shapes expanded to all DOFs (n × 2m).
    """
    w2, Phi = _undamped(sys, omega, omega_max)
    m = w2.size
    Kr = Phi.T @ (sys.K_omega(omega) @ Phi)
    Cr = Phi.T @ (sys.C @ Phi)
    A = np.zeros((2 * m, 2 * m), dtype=complex)
    A[:m, m:] = np.eye(m)
    A[m:, :m] = -Kr
    A[m:, m:] = -Cr
    lam, Y = sla.eig(A)
    return lam, Phi @ Y[:m]


def _groups(sys: ModalSystem) -> list[tuple[str, np.ndarray]]:
    out = [(RIGID_LABELS[d], np.array([i])) for i, d in enumerate(DOFS)]
    out += [(f"mount {name}", idx) for name, idx in sys.internal.items() if len(idx)]
    return out


def _describe(sys: ModalSystem, lam: complex, x: np.ndarray, it: int, conv: bool) -> Mode:
    t = np.real(x.conj() * (sys.M @ x))          # per-DOF share of xᴴMx
    k = int(np.argmax(t))
    shape = x / x[k]
    total = float(t.sum())
    energy = {g: float(t[idx].sum() / total) for g, idx in _groups(sys)}
    ranked = sorted(energy, key=lambda g: -energy[g])
    label = ranked[0]
    if label.startswith("mount "):
        name = label[len("mount "):]
        z = shape[sys.internal[name]]
        if name in sys.rods:                      # amplitudes of sin(nπξ/h) already
            harmonic = int(np.argmax(np.abs(z))) + 1
        else:                                     # project the chain on sin(nπj/(N+1))
            j = np.arange(1, z.size + 1)
            S = np.sin(np.outer(j, j) * math.pi / (z.size + 1))
            harmonic = int(np.argmax(np.abs(S.T @ z))) + 1
        label = f"mount internal {harmonic} of mount {name}"
        second = ranked[1] if len(ranked) > 1 else ""
        if second.startswith("mount ") and energy[second] >= _SHARED:
            # identical mounts coupled through the bodies share their internal modes
            label = label.replace(" of mount ", " of mounts ") + f" + {second[6:]}"
    a = abs(lam)
    return Mode(eigenvalue=lam, frequency=a / (2 * math.pi),
                damped_frequency=lam.imag / (2 * math.pi), damping_ratio=-lam.real / a,
                label=label, energy=energy, shape=shape, iterations=it, converged=conv)


def modes(vehicle_or_model: Vehicle | PlanarModel, n_elements: Any = None,
          mount_model: Any = None, f_max: float | None = None, n_modes: int | None = None,
          tol: float = 1e-10, max_iter: int = 100, basis: float = 4.0,
          rod_modes: int | None = None) -> ModalResult:
    """Natural frequencies, damping ratios and shapes, with the mount internal DOFs.

    Each mode solves (λ²M + λC + K(ω*))·φ = 0 with the mount moduli evaluated
    at the mode's own frequency ω* = Im λ. Starting values: the problem with
    E at f_max, projected on its undamped modes (real part of K) up to
    ``basis``·f_max, linearised (state space) and solved densely; E grows
    with frequency, so every mode whose consistent frequency is below f_max
    is below it there too. Each mode is then
    iterated: E(ω*) → eigenpair of that mode at fixed K (Rayleigh-functional
    inverse iteration from the mode's previous vector) → ω* = Im λ, with ω*
    moved by at most 25 % per step, until |Δω*| <= tol·|λ|. M, C and K are
    those of :func:`assemble_system`; C holds the viscous suspension and tyre
    dampers, the mounts' loss is in Im E. ``rod`` mounts are exact: their
    remainder Δ(λ) (module docstring) joins the same iteration.

    Parameters
    ----------
    vehicle_or_model : Vehicle or PlanarModel
        The vehicle; a model brings its mount representations and N.
    n_elements : int or dict, optional
        N of each chain mount (default 80, or the model's).
    mount_model : {"chain", "spring", "rod"} or dict, optional
        Mount representation (default ``"chain"``, or the model's). Rods have
        infinitely many internal modes and need ``f_max``.
    f_max : float, optional
        Return the modes with natural frequency |λ|/2π <= f_max [Hz] only
        (at N = 80 there are hundreds of internal modes; None: all).
    n_modes : int, optional
        Return the lowest ``n_modes`` only (after ``f_max``).
    tol : float
        Relative tolerance of the frequency iteration.
    max_iter : int
        Iterations allowed per mode.
    basis : float
        Starting values from undamped modes up to ``basis``·f_max (all if
        f_max is None); the final modes are those of the full system.
    rod_modes : int, optional
        Clamped modes kept as DOFs of each rod (default: those up to
        ``basis``·f_max, plus one); the rest is in the exact remainder.

    Returns
    -------
    ModalResult
        The modes by increasing natural frequency; each with frequency
        |λ|/2π, damped frequency Im λ/2π, ζ = −Re λ/|λ|, label by
        kinetic-energy share, shape.
    """
    if f_max is not None and (isinstance(f_max, bool) or not isinstance(f_max, (int, float))
                              or not 0 < f_max < math.inf):
        raise ParameterError(f"f_max must be a frequency > 0 Hz or None; got {f_max!r}.")
    if n_modes is not None and (isinstance(n_modes, bool) or not isinstance(n_modes, int)
                                or n_modes < 1):
        raise ParameterError(f"n_modes must be an integer >= 1 or None; got {n_modes!r}.")
    vehicle, reps = _mounts_of(vehicle_or_model, mount_model, n_elements)
    rods = [vehicle.mount(k) for k, (rep, _) in reps.items() if rep == "rod"]
    if rods and f_max is None:
        raise ParameterError(f"modes: the rod mounts {[r.name for r in rods]} have infinitely "
                             "many internal modes; give f_max [Hz].")
    if rod_modes is None:
        rod_modes = 1
        for mt in rods:   # clamped-clamped rod: f_n = n/(2h)·sqrt(Re E/ρ), E at basis·f_max
            E = _modulus(mt.material, 2 * math.pi * basis * float(f_max or 1.0))
            f1 = math.sqrt(E.real / mt.material.rho) / (2 * mt.h)
            rod_modes = max(rod_modes, math.ceil(basis * float(f_max or 1.0) / f1) + 1)
    sys = assemble_system(vehicle, mount_model=_reps_models(reps), n_elements=_reps_n(reps),
                          rod_modes=rod_modes)
    if f_max is None:
        # E at (about) the highest undamped frequency: every mode is below it.
        omega_ref = 2 * math.pi * 1000.0
        for _ in range(5):
            top = math.sqrt(float(np.max(_undamped(sys, omega_ref, None)[0])))
            done = top <= omega_ref
            omega_ref = max(omega_ref, top)
            if done:
                break
        w, V = _reduced_modes(sys, omega_ref, None)
        keep = w.imag > 0
    else:
        omega_ref = 2 * math.pi * float(f_max)
        w, V = _reduced_modes(sys, omega_ref, basis * omega_ref)
        keep = (w.imag > 0) & (np.abs(w) <= 1.1 * omega_ref)
    found: list[Mode] = []
    for i in np.flatnonzero(keep)[np.argsort(np.abs(w[keep]))]:
        lam, x, it, conv = _track(sys, complex(w[i]), V[:, i], omega_ref, tol, max_iter)
        if lam.imag <= 0:
            continue
        mode = _describe(sys, lam, x, it, conv)
        if f_max is not None and mode.frequency > f_max:
            continue
        dup = any(abs(m.eigenvalue - lam) <= 1e-7 * abs(lam)
                  and _mac(sys.M, m.shape, mode.shape) > 0.5 for m in found)
        if not dup:
            found.append(mode)
    found.sort(key=lambda m: m.frequency)
    if n_modes is not None:
        found = found[:n_modes]
    return ModalResult(modes=tuple(found), dofs=sys.dofs, mounts=sys.mounts,
                       f_max=None if f_max is None else float(f_max))


def plot_modes(result: ModalResult, ax: Any = None) -> Any:
    """Damping ratio against natural frequency (log axis), each mode labelled.

    Parameters
    ----------
    result : ModalResult
        From :func:`modes`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure if None.

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots()
    f, z = result.frequencies, result.damping_ratios
    internal = np.array([m.label.startswith("mount internal") for m in result.modes],
                        dtype=bool)
    ax.semilogx(f[~internal], z[~internal], "o", label="rigid-body modes")
    if internal.any():
        ax.semilogx(f[internal], z[internal], "s", label="mount internal modes")
    done: list[tuple[str, float]] = []
    for m in result.modes:
        text = m.label
        if m.label.startswith("mount internal"):     # clusters of near-equal internal modes
            text = " ".join(m.label.split()[:3])
            k = sum(1 for o in result.modes if o.label.startswith(text + " ")
                    and abs(o.frequency / m.frequency - 1) < 0.01)
            text += f" (x{k})" if k > 1 else ""
        if any(t == text and abs(f / m.frequency - 1) < 0.01 for t, f in done):
            continue
        done.append((text, m.frequency))
        ax.annotate(text, (m.frequency, m.damping_ratio), fontsize=7, rotation=30,
                    xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("natural frequency |λ|/2π [Hz]")
    ax.set_ylabel("damping ratio ζ [-]")
    ax.legend()
    return ax
