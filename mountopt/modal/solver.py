"""Complex modes of the assembled system, mount internal DOFs included.

:func:`assemble_system` builds, from MODEL.md sections 1, 2 and 4, the mass
matrix M, the viscous damping matrix C (suspension and tyre dampers) and the
stiffness K(ω) of all DOFs: the 8 rigid DOFs of :data:`mountopt.physics.topology.DOFS`,
then the internal DOFs of every mount, in vehicle order: the masses
z_1 … z_N of a ``chain`` (z_1 next to the powertrain), none for a
``spring``. The mounts enter K(ω) through the complex modulus E(ω) of
:func:`mountopt.physics.modulus_laws.complex_modulus`, so K is complex and depends on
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

This module holds the solver; the pieces it uses, all re-exported here, are
:mod:`mountopt.modal.system` (assembly, :class:`ModalSystem`),
:mod:`mountopt.modal.rod` (the rods' clamped modes and remainder),
:mod:`mountopt.modal.modal_result` (:class:`Mode`, :class:`ModalResult`, labels) and
:func:`mountopt.plotting.modes.plot_modes`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from mountopt.errors import ParameterError
from mountopt.modal.modal_result import ModalResult, Mode, describe_mode
from mountopt.modal.mount_system import mount_system_modes
from mountopt.modal.rod import RodRemainder, default_rod_modes
from mountopt.modal.system import (
    ModalSystem,
    assemble_system,
    embed,
    mounts_of,
    representation_models,
    representation_n,
)
from mountopt.physics.model import PlanarModel
from mountopt.vehicle.params import Vehicle
from mountopt.vehicle.validation import check_budget

__all__ = [ "modes"]


# --------------------------------------------------------------------------- solver


def _mac(M: sp.csr_matrix, x: np.ndarray, y: np.ndarray) -> float:
    """Mass-weighted modal assurance |xᴴMy|²/((xᴴMx)(yᴴMy))."""
    My = M @ y
    return float(abs(x.conj() @ My) ** 2
                 / (np.real(x.conj() @ (M @ x)) * np.real(y.conj() @ My)))


def _rayleigh(sys: ModalSystem, K: sp.csr_matrix, x: np.ndarray, near: complex,
              extra: RodRemainder | None) -> complex:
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


def _T(sys: ModalSystem, K: sp.csr_matrix, lam: complex, extra: RodRemainder | None
       ) -> sp.csr_matrix:
    T = lam * lam * sys.M + lam * sys.C + K
    return T if extra is None else T + embed(extra(lam), sys.n)


def _dT(sys: ModalSystem, lam: complex, extra: RodRemainder | None) -> sp.csr_matrix:
    """dT/dλ (the remainder by a central difference: it only sets the convergence rate)."""
    d = 2 * lam * sys.M + sys.C
    if extra is None:
        return d
    h = 1e-6 * abs(lam)
    return d + embed((extra(lam + h) - extra(lam - h)) / (2 * h), sys.n)


def _rqi(sys: ModalSystem, K: sp.csr_matrix, lam: complex, x: np.ndarray,
         extra: RodRemainder | None = None, steps: int = 6) -> tuple[complex, np.ndarray]:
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
            extra = RodRemainder(sys, w) if sys.rods else None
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


FLOP_SECONDS = 1e-9
"""Seconds per floating-point operation of the budget estimate (dense LAPACK on one core)."""


def check_mode_budget(reps: dict[str, tuple[str, int]], rod_modes: int,
                      f_max: float | None, expected: int | None = None) -> None:
    """Refuse a mode search estimated above the memory or time budget, before it starts.

    n DOFs = 8 + N per chain + ``rod_modes`` per rod; the dense eigen-solve of the
    2n state holds about eight complex 2n×2n matrices and takes (2n)³ operations, and
    each of the m modes expected (``expected``, default n) is refined by about ten Newton
    steps of n³/3 operations (a rough model, :data:`FLOP_SECONDS` per operation).
    """
    n = 8 + sum(N if rep == "chain" else rod_modes if rep == "rod" else 0
                for rep, N in reps.values())
    nbytes = 8 * 16.0 * (2 * n) ** 2
    m = n if expected is None else min(n, expected)
    seconds = FLOP_SECONDS * ((2 * n) ** 3 + 10 * m * n ** 3 / 3)
    check_budget(f"the mode search with {n} DOFs"
                 + (f" up to {f_max:g} Hz" if f_max else ""), nbytes=nbytes, seconds=seconds,
                 reduce="lower f_max or n_elements (or give n_modes / rod_modes)")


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
        kinetic-energy share, shape. Its ``mount_system_modes`` holds, apart
        from these, the held-frame rigid-body modes of the powertrain on its
        mounts (:func:`mountopt.modal.mount_system.mount_system_modes`, storage
        modulus), the modes that ``MountSystemModeBounds`` bounds.
    """
    if f_max is not None and (isinstance(f_max, bool) or not isinstance(f_max, (int, float))
                              or not 0 < f_max < math.inf):
        raise ParameterError(f"f_max must be a frequency > 0 Hz or None; got {f_max!r}.")
    if n_modes is not None and (isinstance(n_modes, bool) or not isinstance(n_modes, int)
                                or n_modes < 1):
        raise ParameterError(f"n_modes must be an integer >= 1 or None; got {n_modes!r}.")
    vehicle, reps = mounts_of(vehicle_or_model, mount_model, n_elements)
    rods = [vehicle.mount(k) for k, (rep, _) in reps.items() if rep == "rod"]
    if rods and f_max is None:
        raise ParameterError(f"modes: the rod mounts {[r.name for r in rods]} have infinitely "
                             "many internal modes; give f_max [Hz].")
    if rod_modes is None:
        rod_modes = default_rod_modes(rods, basis * float(f_max or 1.0))
    # the modes below f_max: the rigid-body ones and each mount's internal ones (as a rod's)
    expected = None if f_max is None else 12 + len(vehicle.mounts) * default_rod_modes(
        vehicle.mounts, float(f_max))
    check_mode_budget(reps, int(rod_modes), f_max, expected)
    sys = assemble_system(vehicle, mount_model=representation_models(reps),
                          n_elements=representation_n(reps),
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
        mode = describe_mode(sys, lam, x, it, conv)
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
                       f_max=None if f_max is None else float(f_max),
                       mount_system_modes=mount_system_modes(vehicle, "storage"))
