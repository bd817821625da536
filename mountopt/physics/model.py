"""The planar model as one CasADi graph (MODEL.md sections 1, 2, 4, 5).

:class:`PlanarModel` assembles the 8×8 complex dynamic stiffness of the rigid
DOFs from elements, each mount condensed exactly to its 2×2 block
(:mod:`mountopt.physics.elements`), and solves it in real block form
[[A, −B], [B, A]]·[x_re; x_im] = [b_re; b_im]. The per-frequency SX Function

    frf_1(p, f, V, u) -> X_re, X_im, FT_re, FT_im, FS_re, FS_im, qP_re, qP_im, qS_re, qS_im

is a function of the whole flat parameter vector p (every numeric field of
the vehicle, :func:`mountopt.vehicle.parameter_vector.flatten`), the frequency f [Hz], the speed
V [m/s] and the excitation weights u = (road, F_x, F_y, M) of MODEL.md
section 5. It is mapped over the frequency grid. The same Function gives the
numbers of :meth:`PlanarModel.frequency_response` and is the model inside the
optimiser: there is no second model.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Mapping
from typing import Any

import casadi as ca
import numpy as np

from mountopt.errors import NonFiniteError, ParameterError
from mountopt.physics import complex_pairs as cc
from mountopt.physics.elements import MOUNT_MODELS, chain_profile, mount_2x2
from mountopt.physics.frame_condensation import FrameConstants, condense_frame, modal_weights
from mountopt.physics.frequency_response import RESPONSE_SPEED, FrequencyResponse
from mountopt.physics.linsolve import solve_symmetric
from mountopt.physics.maps import map_shared
from mountopt.physics.numeric_call import call_numeric
from mountopt.physics.topology import (
    DOF_INDEX,
    DOFS,
    elements,
    frame_dofs,
    frame_shapes,
    masses,
    mount_data,
    shear_name,
)
from mountopt.vehicle.parameter_vector import (
    ParameterView,
    flatten,
    match_paths,
    parameter_names,
    unflatten,
)
from mountopt.vehicle.params import Vehicle
from mountopt.vehicle.validation import (
    FIELD_RANGES,
    SPEED_RANGE,
    check_choice,
    check_parameter,
    check_parameters,
    check_range,
)

__all__ = ["PlanarModel", "EXCITATIONS", "SHEAR_OUTPUTS", "RECEIVER_OUTPUTS", "assemble"]

SHEAR_OUTPUTS = ("Fsh_re", "Fsh_im", "qPsh_re", "qPsh_im", "qSsh_re", "qSsh_im")
"""The outputs of a model with bonded blocks: force on the frame and end displacements
along each block's shear direction t (rows: :attr:`PlanarModel.blocks`)."""

RECEIVER_OUTPUTS = ("RX_re", "RX_im", "RY_re", "RY_im", "FB_re", "FB_im")
"""Outputs of every model: the displacement u_x, u_y of each receiver (rows:
:attr:`PlanarModel.receivers`) and the blocked force of each mount (rows as ``FS``;
a model with bonded blocks adds ``FBsh_re``, ``FBsh_im``), MODEL.md section 14."""

EXCITATIONS = ("road", "powertrain_fx", "powertrain_fy", "powertrain_moment")
"""Excitation names; the input vector u has one weight for each."""

_I = DOF_INDEX
_TRANSLATION = ("y", "y_f", "y_r", "y_p")
"""DOFs that a rigid vertical translation of the whole vehicle moves by 1."""
SHIFT_HZ = 1.0
"""Corner of the quasi-static road translation taken out of the unknowns [Hz] (see assemble)."""
_N_DOF = len(DOFS)


def _add_element(K: list[list[cc.C]], g1: dict[int, Any], g2: dict[int, Any],
                 D11: cc.C, D12: cc.C, D22: cc.C) -> None:
    """K += D11·g1g1ᵀ + D12·(g1g2ᵀ + g2g1ᵀ) + D22·g2g2ᵀ (symmetric by construction)."""
    for (ga, gb, D) in ((g1, g1, D11), (g1, g2, D12), (g2, g1, D12), (g2, g2, D22)):
        for i, ci in ga.items():
            for j, cj in gb.items():
                K[i][j] = cc.add(K[i][j], cc.scale(ci * cj, D))


def assemble(P: ParameterView, mounts: Mapping[str, tuple[str, int]], omega: Any, V: Any,
             u: Any, frame: Any = None, attachments: list | None = None
             ) -> tuple[list[list[cc.C]], list[cc.C], dict[str, Any]]:
    """Assemble the condensed 8×8 dynamic stiffness K(ω) and the load vector.

    With a ``frame`` of n_m elastic modes (MODEL.md section 14) the system has
    8 + n_m DOFs: the modal coordinates η_j follow the rigid ones, each with unit
    modal mass and modal stiffness ω_j² + 2iζ_jω_jω, and every element attached to
    the sprung mass reads the frame kinematics (:func:`~mountopt.physics.topology.elements`).
    The rigid translation t below does not move the η_j (the modes are orthogonal to
    the rigid motions), so it still strains no element.

    The unknowns are the displacements *relative to a rigid vertical
    translation by the road input*: X = x' + a·u_road·t, with t = 1 on y,
    y_f, y_r, y_p and 0 elsewhere, and a = 1/(1 + (f/f_s)⁴), f_s = 1 Hz
    (:data:`SHIFT_HZ`). The identity holds for any a; the choice takes the
    quasi-static translation out where the vehicle follows the road (f → 0)
    and leaves the unknowns alone where it does not. A translation strains no
    element, so its load K·t is known in closed form (the inertia of the bodies
    and of the mounts, and the tyre springs). At low frequency this keeps the
    relative deflections of the mounts, and so the transmitted force, free of
    cancellation.

    Parameters
    ----------
    P : ParameterView
        Named parameter entries (floats or CasADi symbols).
    mounts : mapping
        ``{mount name: (representation, N)}``.
    omega : float or casadi
        Angular frequency [rad/s].
    V : float or casadi
        Forward speed [m/s].
    u : sequence of 4
        Excitation weights (road displacement [m], F_x [N], F_y [N], M [N m]).
    frame : FrameModes, optional
        The sprung mass's elastic modes (None or n_m = 0: the rigid frame, unchanged).
    attachments : list, optional
        Filled, when given, with one entry per element attached to the sprung mass:
        (g_other, D12, D22, g_sprung, load on the sprung end, kind of element), for the
        condensation of the frame's modes (:func:`condense_frame`).

    Returns
    -------
    K : list of lists of (re, im)
        The 8×8 complex dynamic stiffness, entries as pairs.
    rhs : list of (re, im)
        The load vector of x' (= b − u_road·K·t).
    blocks : dict
        Per mount element (a block's shear element as ``"<mount>.shear"``):
        (D11, D12, Dsum, gP, gS, ex, ey) for the force recovery.
    """
    zero = (0.0, 0.0)
    if frame is not None and frame.n_modes == 0:
        frame = None
    n = _N_DOF + (0 if frame is None else frame.n_modes)
    K = [[zero] * n for _ in range(n)]
    rhs = [zero] * n
    w2 = omega * omega
    mass = masses(P)
    for i, mi in enumerate(mass):
        K[i][i] = (K[i][i][0] - w2 * mi, K[i][i][1])
    if frame is not None:               # unit modal mass: ω_j² − ω² + 2iζ_jω_jω
        for j, (fj, zj) in enumerate(zip(frame.frequencies, frame.damping)):
            wj = 2 * math.pi * fj
            K[_N_DOF + j][_N_DOF + j] = (wj * wj - w2, 2.0 * zj * wj * omega)
    # Load of x': b − a·u_road·K·t. The bodies' inertia under the translation t:
    r = (omega / (2 * math.pi * SHIFT_HZ)) ** 4
    a, one_minus_a = 1.0 / (1.0 + r), r / (1.0 + r)
    ua = u[0] * a
    for dof in _TRANSLATION:
        rhs[_I[dof]] = (ua * w2 * mass[_I[dof]], 0.0)
    for j, dof in enumerate(("x_p", "y_p", "gamma"), start=1):  # F_x, F_y, M on the powertrain
        rhs[_I[dof]] = cc.add(rhs[_I[dof]], (u[j], 0.0))
    blocks = {}
    moduli: dict[str, cc.C] = {}
    # With a frame to condense, an element attached to the sprung mass enters with its
    # sprung end free (that end's force is an unknown of condense_frame): a suspension
    # not at all, a mount as (D11 − D12²/D22)·g_Pg_Pᵀ with its load ℓ·(1 − D12/D22) on the
    # powertrain end; exactly the rigid block less Σ u uᵀ/D22 of condense_frame, without
    # forming the two terms that cancel.
    free = frame is not None and attachments is not None
    for el in elements(P, mounts, frame):
        if el.kind != "mount":
            k = el.spring(omega)
            if not (free and el.kind == "suspension"):
                _add_element(K, el.g1, el.g2, k, cc.neg(k), k)
            if el.kind == "suspension" and attachments is not None:
                attachments.append((el.g2, cc.neg(k), k, el.g1, (0.0, 0.0), "suspension"))
        if el.kind == "tyre":
            # Its load: the road under it, less the translation a·t of the axle; the
            # road is the front input delayed by road_lag/V (e^{-iωl/V} − 1 by expm1).
            if isinstance(el.road_lag, (int, float)) and el.road_lag == 0:
                load = cc.scale(u[0] * one_minus_a, k)
            else:
                delay_m1 = cc.expm1((0.0, -omega * el.road_lag / V))
                load = cc.scale(u[0], cc.mul(k, (delay_m1[0] + one_minus_a, delay_m1[1])))
            (i, c), = el.g1.items()
            rhs[i] = cc.add(rhs[i], cc.scale(c, load))
        if el.kind == "mount":
            # Condensed to its 2×2 block; under t both ends move by e_y along e, which
            # loads them with their own inertia, Dsum = D11 + D12.
            m = el.mount                 # its law, WLF-shifted to its temperature: m.modulus
            rep, N = mounts[m.name]      # a block's two elements share the mount's
            if m.name not in moduli:     # ... and its material's E(ω, T), built once
                moduli[m.name] = m.material_modulus(omega)
            D11, D12, Dsum = mount_2x2(rep, m.A, m.h, m.rho, m.modulus(omega, moduli[m.name]),
                                       omega, N)
            load = cc.scale(-ua * m.ey, Dsum)
            if free:
                ratio = cc.mul(D12, cc.inv(D11))                  # D12/D22
                _add_element(K, el.g1, {}, cc.sub(D11, cc.mul(ratio, D12)), D12, D11)
                ends = ((el.g1, cc.mul(load, (1.0 - ratio[0], -ratio[1]))),)
            else:
                _add_element(K, el.g1, el.g2, D11, D12, D11)
                ends = ((el.g1, load), (el.g2, load))
            for g, ld in ends:
                for i, c in g.items():
                    rhs[i] = cc.add(rhs[i], cc.scale(c, ld))
            blocks[el.name] = (D11, D12, Dsum, el.g1, el.g2, m.ex, m.ey)
            if attachments is not None:
                attachments.append((el.g1, D12, D11, el.g2, load, "mount"))
    return K, rhs, blocks


def _dot(g: dict[int, Any], x: tuple[Any, Any]) -> cc.C:
    re = sum((c * x[0][i] for i, c in g.items()), 0.0)
    im = sum((c * x[1][i] for i, c in g.items()), 0.0)
    return (re, im)


_ELIMINATION_ORDER = [_I[d] for d in ("y_f", "y", "theta", "y_r", "y_p", "x_p", "gamma", "x_r")]
"""Damped DOFs first; x_r (undamped swing-arm axial) last: see :mod:`mountopt.physics.linsolve`."""


def per_mount_values(vehicle: Vehicle, value: Any, what: str, check: Any) -> dict[str, Any]:
    names = vehicle.mount_names
    if isinstance(value, Mapping):
        unknown = set(value) - set(names)
        if unknown:
            raise ParameterError(f"PlanarModel: {what} names unknown mounts {sorted(unknown)}; "
                                 f"mounts are {list(names)}.")
        missing = set(names) - set(value)
        if missing:
            raise ParameterError(f"PlanarModel: {what} has no entry for mounts "
                                 f"{sorted(missing)}.")
        out = dict(value)
    else:
        out = {n: value for n in names}
    for n, v in out.items():
        check(n, v)
    return out


def check_mount_model(name: str, v: Any) -> None:
    check_choice(f"PlanarModel: mount_model for mount '{name}'", v, MOUNT_MODELS)


def check_n_elements(name: str, v: Any) -> None:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
        raise ParameterError(f"PlanarModel: n_elements for mount '{name}' must be an integer "
                             f">= 0 (number of lumped masses); got {v!r}.")


def _jit_options(jit: bool) -> dict[str, Any]:
    if not jit:
        return {}
    if shutil.which("gcc") is None:
        raise RuntimeError("PlanarModel(jit=True) needs a C compiler, and 'gcc' was not found "
                           "on PATH. Install gcc or use jit=False (interpreted, slower).")
    return {"jit": True, "compiler": "shell",
            "jit_options": {"compiler": "gcc", "flags": ["-O1"], "verbose": False}}


class PlanarModel:
    """The 8-DOF planar motorcycle with condensed mounts, as a CasADi graph.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle; its numbers are the default parameter vector ``p0``,
        its mounts fix the structure of the graph.
    mount_model : {"chain", "spring", "rod"} or dict
        Mount representation, for all mounts or by mount name.
    n_elements : int or dict
        Number of lumped masses N of each ``chain`` mount (0: a massless spring).
    jit : bool
        Compile the per-frequency Function with gcc (faster evaluation, a few
        seconds of compilation). Raises RuntimeError if gcc is missing.

    Attributes
    ----------
    frf_1 : casadi.Function
        The per-frequency SX Function (p, f [Hz], V [m/s], u) -> responses:
        ``FS``, ``qP``, ``qS`` along each mount's axis (a block's compression),
        and, when some mounts are bonded blocks, :data:`SHEAR_OUTPUTS` across
        the axis of each block (rows in the order of :attr:`blocks`).
    blocks : tuple of str
        The mounts that are bonded blocks (MODEL.md section 13).
    parameter_names : list of str
        Names of the entries of p.
    p0 : numpy.ndarray
        The vehicle's own parameter vector.
    """

    def __init__(self, vehicle: Vehicle, mount_model: Any = "chain", n_elements: Any = 80,
                 jit: bool = False) -> None:
        if not isinstance(vehicle, Vehicle):
            raise ParameterError(f"PlanarModel: vehicle must be a Vehicle; got {vehicle!r}.")
        self.vehicle = vehicle
        models = per_mount_values(vehicle, mount_model, "mount_model", check_mount_model)
        ns = per_mount_values(vehicle, n_elements, "n_elements", check_n_elements)
        self.mounts = {n: (models[n], int(ns[n]) if models[n] == "chain" else 0)
                       for n in vehicle.mount_names}
        self.blocks = tuple(mt.name for mt in vehicle.mounts if mt.block)
        frame = vehicle.frame
        self.frame = frame if frame is not None and frame.n_modes > 0 else None
        self.dofs = (*DOFS, *frame_dofs(self.frame))
        self.n_modes = len(self.dofs) - len(DOFS)
        self.receivers = tuple(name for name, _ in vehicle.receivers)
        self.parameter_names, self.p0 = flatten(vehicle)
        self.jit = jit
        self._opts = _jit_options(jit)
        # the receivers' points are numbers of the graph (not entries of p)
        key = (tuple(self.parameter_names), tuple(self.mounts.items()), self.blocks,
               tuple((n, float(pt.x), float(pt.y)) for n, pt in vehicle.receivers), bool(jit))
        if self.frame is not None:
            # a frame's mode shapes are numbers of the graph too
            self.frf_1, self._mapped = self._build(), {}
        else:
            if key not in _GRAPHS:
                # without a frame the graph depends on the names of p, the representations,
                # the receivers and jit only: a model of another vehicle of that structure
                # (a design, a problem built again) takes its Functions (saves 0.2 s)
                if len(_GRAPHS) >= _GRAPHS_KEPT:
                    _GRAPHS.pop(next(iter(_GRAPHS)))
                _GRAPHS[key] = (self._build(), {})
            self.frf_1, self._mapped = _GRAPHS[key]
        self._checked: dict[bytes, np.ndarray] = {}     # vectors already validated

    # ------------------------------------------------------------------ graph
    def _build(self) -> ca.Function:
        names = parameter_names(self.vehicle)
        p = ca.SX.sym("p", len(names))
        f = ca.SX.sym("f")
        V = ca.SX.sym("V")
        u = ca.SX.sym("u", len(EXCITATIONS))
        P = ParameterView(names, p)
        omega = 2 * math.pi * f
        attachments: list = []
        K, rhs, blocks = assemble(P, self.mounts, omega, V, u, self.frame, attachments)
        ua = u[0] / (1.0 + (f / SHIFT_HZ) ** 4)           # a·u_road of assemble
        g_of: dict[int, cc.C] = {}          # a moved attachment's index -> its force g_e
        if self.n_modes:            # the frame's modes condensed out exactly: 8 + r DOFs
            hoisted = FrameConstants(attachments, blocks)
            pairs: list[tuple[int, int]] = []
            h_re, h_im = [], []

            def receptance(e: int, e2: int) -> cc.C:
                # H_ee' is an input of the per-frequency graph (formed in _frame_map)
                pairs.append((e, e2))
                h_re.append(ca.SX.sym(f"H_re_{e}_{e2}"))
                h_im.append(ca.SX.sym(f"H_im_{e}_{e2}"))
                return h_re[-1], h_im[-1]

            cond = condense_frame(K, rhs, attachments, self.frame, receptance,
                                  _ELIMINATION_ORDER)
            att = cond.att
            r = len(att)
            sol_re, sol_im = solve_symmetric(cond.K, cond.rhs, cond.order, scale=False)
            z = [(sol_re[_N_DOF + e], sol_im[_N_DOF + e]) for e in range(r)]
            for a_e, g_e in zip(att, cond.forces(z)):
                g_of[a_e[4]] = g_e
            # η enters the outputs as symbols: their parts in η are added outside
            # (η = Λ⁻¹·C·z over all frequencies at once, in _frame_map)
            eta_re = ca.SX.sym("eta_re", self.n_modes)
            eta_im = ca.SX.sym("eta_im", self.n_modes)
            re = sol_re[:_N_DOF] + ca.vertsplit(eta_re)
            im = sol_im[:_N_DOF] + ca.vertsplit(eta_im)
        else:
            re, im = solve_symmetric(K, rhs, _ELIMINATION_ORDER)
        attached = {id(a_e[3]): i for i, a_e in enumerate(attachments)}
        xr_rel, xi = ca.vertcat(*re), ca.vertcat(*im)
        t = ca.DM([1.0 if d in _TRANSLATION else 0.0 for d in self.dofs])
        xr = xr_rel + ua * t
        FT = [(0.0, 0.0), (0.0, 0.0)]
        FS, qPs, qSs = [], [], []
        Fsh, qPsh, qSsh = [], [], []
        FB, FBsh = [], []
        DS, DSsh = [], []           # D22 of each element, for its blocked force (frame)
        for name in (*self.mounts, *(shear_name(b) for b in self.blocks)):
            D11, D12, Dsum, gP, gS, ex, ey = blocks[name]
            qP, qS = _dot(gP, (xr_rel, xi)), _dot(gS, (xr_rel, xi))
            if attached.get(id(gS)) in g_of:
                # the unknown g_e of condense_frame is this force: −(D12 q_P' + D22 q_S') + ℓ
                F = g_of[attached[id(gS)]]
            else:
                # F_S = −(D21 q_P + D22 q_S) with q = q' + u_road·e_y at both ends
                F = cc.sub(cc.neg(cc.add(cc.mul(D12, qP), cc.mul(D11, qS))),
                           cc.scale(ua * ey, Dsum))
            # blocked: the frame end moves with the rigid motion only, F_B = F + D22·(q_S −
            # q_S,rigid); the modal stage adds D22 times the part of q_S in η
            FT = [cc.add(FT[0], cc.scale(ex, F)), cc.add(FT[1], cc.scale(ey, F))]
            into = ((FS, qPs, qSs, FB, DS) if name in self.mounts
                    else (Fsh, qPsh, qSsh, FBsh, DSsh))
            into[0].append(F)
            into[1].append((qP[0] + ua * ey, qP[1]))
            into[2].append((qS[0] + ua * ey, qS[1]))
            into[3].append(F)
            into[4].append(D11)
        RX, RY = [], []             # receivers: u_x = −b·θ + Σφx·η, u_y = y + a·θ + Σφy·η
        for rname, pt in self.vehicle.receivers:
            phx, phy = frame_shapes(self.frame, rname, pt.x, pt.y)
            ux = [-pt.y * xr[_I["theta"]], -pt.y * xi[_I["theta"]]]
            uy = [xr[_I["y"]] + pt.x * xr[_I["theta"]], xi[_I["y"]] + pt.x * xi[_I["theta"]]]
            for j, (px, py) in enumerate(zip(phx, phy)):
                k = _N_DOF + j
                ux = [ux[0] + px * xr[k], ux[1] + px * xi[k]]
                uy = [uy[0] + py * xr[k], uy[1] + py * xi[k]]
            RX.append(tuple(ux))
            RY.append(tuple(uy))

        def col(pairs: list[cc.C], k: int) -> ca.SX:
            return ca.vertcat(*[z[k] for z in pairs]) if pairs else ca.SX(0, 1)

        outs = [xr, xi, col(FT, 0), col(FT, 1), col(FS, 0), col(FS, 1),
                col(qPs, 0), col(qPs, 1), col(qSs, 0), col(qSs, 1)]
        onames = ["X_re", "X_im", "FT_re", "FT_im", "FS_re", "FS_im",
                  "qP_re", "qP_im", "qS_re", "qS_im"]
        if self.blocks:             # the shear elements' rows (a pad model has none)
            outs += [col(Fsh, 0), col(Fsh, 1), col(qPsh, 0), col(qPsh, 1),
                     col(qSsh, 0), col(qSsh, 1)]
            onames += list(SHEAR_OUTPUTS)
        outs += [col(RX, 0), col(RX, 1), col(RY, 0), col(RY, 1), col(FB, 0), col(FB, 1)]
        onames += list(RECEIVER_OUTPUTS)
        if self.blocks:
            outs += [col(FBsh, 0), col(FBsh, 1)]
            onames += ["FBsh_re", "FBsh_im"]
        if not self.n_modes:
            return ca.Function("frf_1", [p, f, V, u], outs, ["p", "f", "V", "u"], onames,
                               dict(self._opts))
        # With a frame, what does not depend on ω (the mode shapes at the attachments, their
        # products, the outputs' coefficients of η) is one Function of p, evaluated once
        # per call; what is linear in the modal weights Λ⁻¹ (the receptance H, η and the
        # outputs' parts in η) is formed in _frame_map as products of matrices over all
        # frequencies at once; the per-frequency Function solves for X and g (its common
        # subexpressions merged by ca.cse: the same operations, fewer of them).
        eta = ca.vertcat(eta_re, eta_im)
        modal, coefficients = [], []
        for k in range(0, len(outs), 2):
            o_re, o_im = outs[k], outs[k + 1]
            if not ca.depends_on(ca.vertcat(o_re, o_im), eta):
                continue
            M = ca.jacobian(o_re, eta_re)
            if (ca.depends_on(M, ca.vertcat(f, V, u, eta)) or ca.depends_on(o_re, eta_im)
                    or ca.depends_on(o_im, eta_re)
                    or not ca.is_equal(ca.simplify(ca.jacobian(o_im, eta_im) - M),
                                       ca.SX.zeros(*M.shape), 1)):
                raise AssertionError(f"PlanarModel: output {onames[k]} is not real-linear "
                                     "in the modal coordinates")
            modal.append(k)
            coefficients.append(hoisted.in_p(M))
        outs = [ca.substitute(o, eta, ca.SX.zeros(eta.shape)) for o in outs]
        # each blocked force's D22 (its part in η is added in the modal stage), then the
        # unknowns z, of which η = Λ⁻¹·C·z (C the projections of what each stands for)
        self._blocked = [(onames.index(q), onames.index(b), len(outs) + 2 * i)
                         for i, (q, b) in enumerate([("qS_re", "FB_re"), ("qSsh_re", "FBsh_re")]
                                                    [:2 if self.blocks else 1])]
        outs += [col(DS, 0), col(DS, 1)] + ([col(DSsh, 0), col(DSsh, 1)] if self.blocks else [])
        outs += [ca.vertcat(*[z_e[0] for z_e in z]) if z else ca.SX(0, 1),
                 ca.vertcat(*[z_e[1] for z_e in z]) if z else ca.SX(0, 1)]
        CC, C, SC, D = cond.matrices(pairs, self.n_modes)
        compliance = ca.Function("support_compliance", [p, f], D, ["p", "f"], ["D_re", "D_im"])
        c = hoisted.symbols()
        h_re = ca.vertcat(*h_re) if h_re else ca.SX(0, 1)
        h_im = ca.vertcat(*h_im) if h_im else ca.SX(0, 1)
        pre = ca.Function("frame_constants", [p],
                          [hoisted.values(), hoisted.in_p(CC), hoisted.in_p(C), SC,
                           *coefficients],
                          ["p"], ["c", "CC", "C", "SC", *[f"M_{onames[k]}" for k in modal]])
        dnames = ["D22_re", "D22_im"] + (["D22sh_re", "D22sh_im"] if self.blocks else [])
        core = ca.Function("frf_frame_core", [p, c, h_re, h_im, f, V, u], ca.cse(outs),
                           ["p", "c", "H_re", "H_im", "f", "V", "u"],
                           [*onames, *dnames, "z_re", "z_im"])
        if not self.jit:
            self._frame_fns = (pre, core, modal, False, compliance)
            return self._frame_map("frf_1", 1, 1, None)
        # Compiled, the modal stage runs per frequency inside the generated code (its
        # products are cheap there; over all frequencies as interpreted matrices they cost
        # more than they save): the same stage on one frequency's column.
        consts = [ca.SX.sym(nm, sp) for nm, sp in
                  zip(pre.name_out()[1:], [pre.sparsity_out(i) for i in range(1, pre.n_out())])]
        full = self._modal_stage(f, consts[0], consts[1], consts[2], D, consts[3:], modal,
                                 lambda hr, hi: core(p, c, hr, hi, f, V, u))
        inner = ca.Function("frf_frame", [p, c, *consts, f, V, u], ca.cse(full),
                            ["p", "c", *pre.name_out()[1:], "f", "V", "u"], list(onames),
                            dict(self._opts))
        self._frame_fns = (pre, inner, modal, True, compliance)
        return self._frame_map("frf_1", 1, 1, None)

    def _modal_stage(self, f: Any, CC: Any, C: Any, SC: Any, D: list[Any], Ms: list[Any],
                     modal: list[int], call: Any) -> list[Any]:
        """The outputs with the frame's modes: H = CC·Λ⁻¹ + SC·D at the attachments (D the
        supports' compliances), the per-frequency solve ``call(H_re, H_im)`` (its outputs
        and z), η = Λ⁻¹ ∘ (C·z), each output ``modal[i]`` plus Ms[i]·η, and each blocked
        force plus D22 times its element's q_S part in η; on the row ``f`` of any number of
        frequencies (MX over a grid, or SX on one)."""
        w_re, w_im = modal_weights(self.frame, f)
        outs = call(ca.mtimes(CC, w_re) + ca.mtimes(SC, D[0]),
                    ca.mtimes(CC, w_im) + ca.mtimes(SC, D[1]))
        Cg_re, Cg_im = ca.mtimes(C, outs[-2]), ca.mtimes(C, outs[-1])
        eta_re = w_re * Cg_re - w_im * Cg_im
        eta_im = w_re * Cg_im + w_im * Cg_re
        outs = list(outs[:-2])
        parts = {}
        for k, M in zip(modal, Ms):
            parts[k] = (ca.mtimes(M, eta_re), ca.mtimes(M, eta_im))
            outs[k] = outs[k] + parts[k][0]
            outs[k + 1] = outs[k + 1] + parts[k][1]
        for kq, kb, kd in self._blocked:       # F_B = F + D22 ∘ (q_S's part in η)
            if kq in parts:
                (q_re, q_im), d_re, d_im = parts[kq], outs[kd], outs[kd + 1]
                outs[kb] = outs[kb] + d_re * q_re - d_im * q_im
                outs[kb + 1] = outs[kb + 1] + d_re * q_im + d_im * q_re
        return outs[:self._blocked[0][2]]

    def _frame_map(self, name: str, n: int, m: int, shared: tuple[str, ...] | None
                   ) -> ca.Function:
        """(p, f 1×n, V 1×m, u 4×m) -> outputs of the frame's per-frequency Function, its
        ω-independent inputs formed once from p (the per-frequency Function mapped ``n``
        times with the inputs ``shared`` shared, or called once when ``shared`` is None).
        Interpreted, the modal stage (:meth:`_modal_stage`) runs here, as products of
        matrices over the ``n`` frequencies; compiled, inside the per-frequency Function."""
        pre, inner, modal, inside, compliance = self._frame_fns
        names = inner.name_in()
        if shared is not None:
            if inside:
                shared = (*shared, *pre.name_out()[1:])
            inner = map_shared(inner, n, [names.index(s) for s in shared])
        p = ca.MX.sym("p", pre.size1_in(0))
        f, V, u = ca.MX.sym("f", 1, n), ca.MX.sym("V", 1, m), ca.MX.sym("u", len(EXCITATIONS), m)
        c, CC, C, SC, *Ms = pre(p)
        if inside:
            outs = inner(p, c, CC, C, SC, *Ms, f, V, u)
            onames = inner.name_out()
        else:
            D = map_shared(compliance, n, [0])(p, f)
            outs = self._modal_stage(f, CC, C, SC, D, Ms, modal,
                                     lambda hr, hi: inner(p, c, hr, hi, f, V, u))
            onames = inner.name_out()[:self._blocked[0][2]]
        return ca.Function(name, [p, f, V, u], outs, ["p", "f", "V", "u"], onames)

    def frf(self, n: int, points: bool = False) -> ca.Function:
        """The per-frequency Function mapped over ``n`` frequencies (cached).

        Inputs p (n_p×1, shared), f (1×n), V (1×1, shared), u (4×1, shared);
        each output is (rows × n). ``points``: V (1×n) and u (4×n) mapped too, one
        column per (f, V, u) point.
        """
        key = (n, "points") if points else n
        if key not in self._mapped:
            if self.n_modes:
                self._mapped[key] = (self._frame_map("frf_points", n, n, ("p", "c")) if points
                                     else self._frame_map("frf", n, 1, ("p", "c", "V", "u")))
            elif points:
                self._mapped[key] = map_shared(self.frf_1, n, [0])
            else:
                self._mapped[key] = map_shared(self.frf_1, n, [0, 2, 3])
        return self._mapped[key]

    def frf_outputs(self, n: int, outputs: tuple[str, ...]) -> ca.Function:
        """:meth:`frf` (``points=False``) with only the ``outputs`` named, in that order (the
        same inputs and numbers). Without a frame the per-frequency Function is cut to what
        they need, so that its derivatives compute no other output (a road event's
        excursions read qP and qS alone: their forward derivative 20 % cheaper); with a
        frame, the outputs of :meth:`frf`."""
        outputs = tuple(outputs)
        names = list(self.frf_1.name_out())
        unknown = [o for o in outputs if o not in names]
        if unknown or not outputs:
            raise ParameterError(f"frf_outputs: outputs must name outputs of the model's "
                                 f"response {names}; got {list(outputs)!r}.")
        key = (n, "outputs", outputs)
        if key not in self._mapped:
            if self.n_modes or not self.frf_1.is_a("SXFunction"):
                full = self.frf(n)
                ins = full.mx_in()
                out = dict(zip(full.name_out(), full.call(ins)))
                self._mapped[key] = ca.Function("frf_outputs", ins, [out[k] for k in outputs],
                                                full.name_in(), list(outputs))
            else:
                sx = self.frf_1.sx_in()
                out = dict(zip(names, self.frf_1.call(sx)))
                one = ca.Function("frf_outputs_1", sx, [out[k] for k in outputs],
                                  self.frf_1.name_in(), list(outputs))
                self._mapped[key] = map_shared(one, n, [0, 2, 3])
        return self._mapped[key]

    def order_response(self, motor: Any = None, rpm: Any = None, load: float = 1.0,
                       orders: Any = None, params: Any = None) -> Any:
        """The motor's orders over a run-up (MODEL.md section 10), all in one call.

        Delegates to :func:`mountopt.physics.order_run_up.order_response`: ``motor``
        (default the vehicle's), ``rpm`` (default 1000 to n_max in 500 rpm steps),
        load fraction ``load``; returns an
        :class:`~mountopt.physics.order_response.OrderResponse`.
        """
        from mountopt.physics.order_run_up import order_response
        if rpm is None:
            top = (motor or self.vehicle.motor).n_max if (motor or self.vehicle.motor) else 6e3
            rpm = np.arange(1000.0, top + 1e-9, 500.0)
        return order_response(self, motor, rpm, load, orders, params)

    # ------------------------------------------------------------------ numbers
    def parameters(self, params: Any = None) -> np.ndarray:
        """The parameter vector: ``p0`` updated by a dict ``{name: value}``, or a full vector.

        Names of the dict may hold ``*`` wildcards, one name segment each:
        ``{"mounts.*.temperature": 253.15}`` sets every mount's temperature [K].
        """
        if params is None:
            return self.p0.copy()
        key = None
        if isinstance(params, Vehicle):
            names, vec = flatten(params)
            if names != self.parameter_names:
                raise ParameterError("PlanarModel: the vehicle given as params has another "
                                     "mount structure than the model's; build a new model.")
            if not _same_frame(params, self.vehicle):
                raise ParameterError("PlanarModel: the vehicle given as params has another "
                                     "frame (modes) or other receivers than the model's, "
                                     "which are built into its graph; build a new model.")
            return vec
        if isinstance(params, Mapping):
            vec = self.p0.copy()
            idx = {n: i for i, n in enumerate(self.parameter_names)}
            for k, v in params.items():
                hits = match_paths(k, self.parameter_names) if "*" in k else [k]
                if not hits or hits[0] not in idx:
                    raise KeyError(f"unknown parameter {k!r}; see PlanarModel.parameter_names"
                                   " ('*' matches one name segment)")
                for n in hits:
                    vec[idx[n]] = check_parameter(n, v, "params")
        else:
            key = _vector_key(params, len(self.parameter_names))
            if key is not None and key in self._checked:
                return self._checked[key].copy()
            vec = check_parameters(self.parameter_names, params, "params")
        try:                                # the checks across fields (b < p, load path)
            unflatten(self.vehicle, vec)
        except ParameterError as err:
            raise ParameterError(f"params: {err}") from None
        if key is not None:
            # the report and the peak checks evaluate one design many times: its
            # validation (≈ 5 ms, entry by entry and across fields) is done once
            if len(self._checked) >= _CHECKED_VECTORS:
                self._checked.pop(next(iter(self._checked)))
            self._checked[key] = vec.copy()
        return vec

    @staticmethod
    def excitation_vector(excitation: str) -> np.ndarray:
        """The weights u of a named excitation (one of :data:`EXCITATIONS`)."""
        check_choice("excitation", excitation, EXCITATIONS)
        u = np.zeros(len(EXCITATIONS))
        u[EXCITATIONS.index(excitation)] = 1.0
        return u

    def _evaluate(self, f_hz: Any, speed: float, excitation: str, params: Any) -> dict:
        f = _check_frequencies(f_hz)
        V = _check_speed(speed)
        u = self.excitation_vector(excitation)
        p = self.parameters(params)
        out = call_numeric(self.frf(f.size), [p, f[None, :], V, u])
        res = dict(zip(self.frf_1.name_out(), out))
        for k, v in res.items():
            bad = ~np.isfinite(v)
            if bad.any():
                i = int(np.flatnonzero(bad.any(axis=0))[0]) if v.ndim == 2 else 0
                raise NonFiniteError(f"PlanarModel: the {excitation} response ({k}) is not "
                                     f"finite at f = {f[i]:g} Hz, V = {V:g} m/s, with "
                                     f"{self.describe_changes(p)}.")
        return res

    def outputs(self, f_hz: Any, speed: float = RESPONSE_SPEED, excitation: str = "road",
                params: Any = None) -> dict[str, np.ndarray]:
        """The raw outputs of ``frf_1`` (``X_re`` … ``qS_im``, rows × n_f) at ``f_hz`` [Hz]."""
        return self._evaluate(f_hz, speed, excitation, params)

    def transient(self, event: Any, speed: float, duration: float | None = None,
                  dt: float | None = None, *, params: Any = None, seat_x: float = 0.0,
                  tol: float = 1e-4, check: bool = True) -> Any:
        """Transient response to a road event (MODEL.md section 12).

        The inverse Fourier transform of this model's road response times the
        event's spectrum, exact for profiles that end at another height
        (:mod:`mountopt.physics.road_transient`).

        Parameters
        ----------
        event : RoadEvent
            :class:`~mountopt.physics.road_events.Bump`, ``Pothole``, ``Ramp``
            or ``MeasuredProfile``.
        speed : float
            V [m/s], > 0.
        duration, dt : float, optional
            Record length and step [s]; by default chosen from the model
            (slowest decay, highest frequency that matters) for ``tol``.
        params : dict, array or Vehicle, optional
            Parameter values other than the model's vehicle.
        seat_x : float
            Seat position forward of the sprung centre of mass [m].
        tol : float
            Target relative change under doubling of record and bandwidth.
        check : bool
            Recompute with both doubled and report the change (``.tolerance``);
            an automatic record that misses ``tol`` is doubled (at most twice).

        Returns
        -------
        TimeResponse
        """
        from mountopt.physics.road_transient import transient_response
        return transient_response(self, event, _check_speed(speed), duration=duration, dt=dt,
                                  params=params, seat_x=seat_x, tol=tol, check=check,
                                  dofs=self.dofs,
                                  translation=tuple(_I[d] for d in _TRANSLATION))

    def point_rows(self, a: float, b: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The rows (c_x, c_y) over :attr:`dofs` with u_x = c_x·X, u_y = c_y·X at the sprung
        point (a, b) [m] (MODEL.md sections 1, 14), e.g. the seat of section 6 at (seat_x, 0).

        Rigid kinematics plus the frame's shapes there: the beam preset's at any point on
        the beam; modal data's at its point within 1 mm of (a, b) (ParameterError naming
        the point otherwise: add it to the data, e.g. as a receiver).
        """
        cx = np.zeros(len(self.dofs))
        cy = np.zeros(len(self.dofs))
        cx[_I["theta"]], cy[_I["y"]], cy[_I["theta"]] = -b, 1.0, a
        fr = self.frame
        if fr is None:
            return cx, cy
        if fr.beam is not None:
            fr.beam.check_point(f"({a:g}, {b:g})", a)
            phx, phy = frame_shapes(fr, "", float(a), float(b))
        else:
            near = [n for n, (pa, pb) in zip(fr.points, fr.coordinates)
                    if math.hypot(pa - a, pb - b) <= 1e-3]
            if not near:
                raise ParameterError(f"the frame's modal data ({fr.source or 'arrays'}) has no "
                                     f"point at ({a:g}, {b:g}) m (within 1 mm), where a response"
                                     " is asked; add that point to the data (e.g. as a "
                                     "receiver of the vehicle).")
            phx, phy = frame_shapes(fr, near[0], a, b)
        cx[len(DOFS):] = phx
        cy[len(DOFS):] = phy
        return cx, cy

    def describe_changes(self, p: np.ndarray) -> str:
        """The parameters of ``p`` that differ from the model's vehicle, as text."""
        diff = [f"{n} = {v:g}" for n, v, v0 in zip(self.parameter_names, p, self.p0) if v != v0]
        if not diff:
            return "the model's own vehicle parameters"
        return "parameters " + ", ".join(diff[:8]) + (" ..." if len(diff) > 8 else "")

    def frequency_response(self, f_hz: Any, speed: float = RESPONSE_SPEED,
                           excitation: str = "road",
                           params: Any = None) -> FrequencyResponse:
        """Frequency response per unit input (MODEL.md section 5).

        Parameters
        ----------
        f_hz : array_like
            Frequencies [Hz], > 0.
        speed : float
            Forward speed V [m/s], > 0 (sets the wheelbase delay of the road input).
        excitation : str
            One of :data:`EXCITATIONS`.
        params : dict, array or Vehicle, optional
            Parameter values other than the model's vehicle (no rebuild).

        Returns
        -------
        FrequencyResponse
        """
        f = _check_frequencies(f_hz)
        o = self._evaluate(f, speed, excitation, params)
        X = (o["X_re"] + 1j * o["X_im"]).T
        FT = (o["FT_re"] + 1j * o["FT_im"]).T
        FS = (o["FS_re"] + 1j * o["FS_im"]).T
        qP = (o["qP_re"] + 1j * o["qP_im"]).T
        qS = (o["qS_re"] + 1j * o["qS_im"]).T
        names = list(self.mounts)
        forces = {n: FS[:, i] for i, n in enumerate(names)}
        if self.blocks:
            Fsh = (o["Fsh_re"] + 1j * o["Fsh_im"]).T
            forces.update({shear_name(n): Fsh[:, i] for i, n in enumerate(self.blocks)})
        p = self.parameters(params)
        angle = {n: float(p[self.parameter_names.index(f"mounts.{n}.angle")]) for n in names}
        RX = (o["RX_re"] + 1j * o["RX_im"]).T
        RY = (o["RY_re"] + 1j * o["RY_im"]).T
        FB = (o["FB_re"] + 1j * o["FB_im"]).T
        blocked = {n: FB[:, i] for i, n in enumerate(names)}
        if self.blocks:
            FBsh = (o["FBsh_re"] + 1j * o["FBsh_im"]).T
            blocked.update({shear_name(n): FBsh[:, i] for i, n in enumerate(self.blocks)})
        return FrequencyResponse(
            frequency=f, responses={d: X[:, i] for i, d in enumerate(self.dofs)},
            receivers={r: np.column_stack([RX[:, i], RY[:, i]])
                       for i, r in enumerate(self.receivers)},
            blocked_forces=blocked,
            transmitted_force=FT, mount_forces=forces,
            excitation=excitation, speed=float(speed),
            mount_model={n: self.mounts[n][0] for n in names},
            mount_displacements={n: np.column_stack([qP[:, i], qS[:, i]])
                                 for i, n in enumerate(names)},
            mount_angles=angle)

    def mount_profile(self, mount: str, f_hz: Any, speed: float = RESPONSE_SPEED,
                      excitation: str = "road", params: Any = None) -> np.ndarray:
        """Displacement along a chain mount: the internal wave shape.

        Returns a complex array of shape (n_f, N + 2): column 0 is the
        powertrain end q_P, columns 1..N the lumped masses z_1..z_N, column
        N + 1 the frame end q_S, all along the mount axis e [m per unit input].
        """
        if mount not in self.mounts:
            raise KeyError(f"no mount {mount!r}; mounts are {list(self.mounts)}")
        model, N = self.mounts[mount]
        if model != "chain" or N == 0:
            raise ParameterError(f"mount_profile: mount '{mount}' is a {model!r} with N = {N}; "
                                 "the profile needs a chain mount with N >= 1.")
        f = _check_frequencies(f_hz)
        o = self._evaluate(f, speed, excitation, params)
        k = list(self.mounts).index(mount)
        qP = o["qP_re"][k] + 1j * o["qP_im"][k]
        qS = o["qS_re"][k] + 1j * o["qS_im"][k]
        m = mount_data(ParameterView(self.parameter_names, self.parameters(params)), mount)
        omega = 2 * np.pi * f
        E = m.modulus(omega)
        z = [chain_profile(m.A, m.h, m.rho, E, omega, N, (qP.real, qP.imag), (qS.real, qS.imag), j)
             for j in range(1, N + 1)]
        inner = np.stack([cc.to_complex(zj) for zj in z], axis=1)
        return np.column_stack([qP, inner, qS])

    def dynamic_stiffness(self, f_hz: float, params: Any = None) -> np.ndarray:
        """The condensed complex dynamic stiffness matrix at one frequency [SI]:
        8×8, or (8 + n_m)² with a flexible frame (DOFs :attr:`dofs`)."""
        f = float(_check_frequencies([f_hz])[0])
        P = ParameterView(self.parameter_names, self.parameters(params))
        K, _, _ = assemble(P, self.mounts, 2 * math.pi * f, 1.0, np.zeros(4), self.frame)
        return np.array([[complex(float(re), float(im)) for (re, im) in row] for row in K])


def _same_frame(a: Vehicle, b: Vehicle) -> bool:
    """Whether two vehicles have the same frame modes and receivers (the graph's structure):
    the same beam preset (its shapes follow the mounts), or equal modal data."""
    if a.receivers != b.receivers:
        return False
    fa, fb = a.frame, b.frame
    if fa is None or fb is None:
        return fa is fb or (fa or fb).n_modes == 0
    if fa.beam is not None or fb.beam is not None:
        return fa.beam == fb.beam
    return fa == fb


_GRAPHS: dict[tuple[Any, ...], tuple[ca.Function, dict[int, ca.Function]]] = {}
"""The per-frequency Function and its maps of every model structure built in this process."""
_GRAPHS_KEPT = 16

_CHECKED_VECTORS = 64
"""How many validated parameter vectors a model remembers (:meth:`PlanarModel.parameters`)."""


def _vector_key(params: Any, n: int) -> bytes | None:
    """The bytes of a float vector of ``n`` entries (its validation is remembered), else
    None (anything else is validated on every call)."""
    if (isinstance(params, np.ndarray) and params.dtype == np.float64
            and params.size == n and params.ndim <= 2):
        return np.ascontiguousarray(params).ravel().tobytes()
    return None


def _check_frequencies(f_hz: Any) -> np.ndarray:
    try:
        f = np.atleast_1d(np.asarray(f_hz, dtype=float)).ravel()
    except (TypeError, ValueError):
        raise ParameterError(f"f_hz must be real frequencies > 0 [Hz]; got {f_hz!r}.") from None
    if f.size == 0:
        raise ParameterError("f_hz must hold at least one frequency [Hz]; got an empty array.")
    bad = ~np.isfinite(f) | (f <= 0)
    if bad.any():
        raise ParameterError(f"f_hz must be finite and > 0 Hz; got {float(f[bad][0])!r} "
                             f"(at index {int(np.argmax(bad))}).")
    top = FIELD_RANGES["f_hz"].hi
    if float(f.max()) > top:
        i = int(np.argmax(f))
        raise ParameterError(f"f_hz must be <= {top:g} Hz, {FIELD_RANGES['f_hz'].why}; got "
                             f"{float(f[i])!r} (at index {i}).")
    return f


def _check_speed(speed: Any) -> float:
    return check_range("speed", speed, SPEED_RANGE)
