"""The element topology of the planar model: bodies and two-node elements, declared once.

MODEL.md sections 1 and 2. Every element of the vehicle (the two suspensions,
the two tyres, the swing arm and each mount) is a two-node element acting
along a unit direction e between two points. Its end displacements are the
projections q_1 = g_1·X and q_2 = g_2·X of the 8 rigid DOFs X
(:data:`DOFS`), and it adds to any assembly

    D11·g_1g_1ᵀ + D12·(g_1g_2ᵀ + g_2g_1ᵀ) + D22·g_2g_2ᵀ,

with (D11, D12, D22) = (k, −k, k) for a spring of complex stiffness
k + iωc and the condensed 2×2 block of :mod:`mountopt.physics.elements` for a
mount. A tyre's second end is the road (g_2 = {}); its road input is the
front one delayed by :attr:`Element.road_lag`/V.

:func:`elements` returns that declaration for a parameter view ``P`` (anything
read by name: :class:`~mountopt.vehicle.parameters.ParameterView`, a numeric one, or
the metrics' graph context), so its entries are floats or CasADi symbols alike.
Every assembly reads it: the condensed 8×8 model
(:func:`mountopt.physics.model.assemble`), the full M, C, K(ω) of the modes
(:func:`mountopt.modes.system.assemble_system`) and the statics of the
powertrain on its mounts (:mod:`mountopt.physics.statics`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import casadi as ca

from mountopt.physics import complex_pairs as cc
from mountopt.physics.material import law_modulus, wlf_shift
from mountopt.vehicle.params import LAW_FIELDS, material_law

__all__ = ["DOFS", "DOF_INDEX", "POWERTRAIN_DOFS", "ELEMENT_KINDS", "MountData", "Element",
           "masses", "mount_data", "mount_element", "elements", "projection"]

DOFS = ("y", "theta", "y_f", "x_r", "y_r", "x_p", "y_p", "gamma")
"""The 8 rigid DOFs, in the order of MODEL.md section 1."""
DOF_INDEX = {name: i for i, name in enumerate(DOFS)}
"""Index of each rigid DOF."""
POWERTRAIN_DOFS = ("x_p", "y_p", "gamma")
"""The powertrain's rigid DOFs (the mount system of the statics)."""
ELEMENT_KINDS = ("suspension", "tyre", "swing_arm", "mount")

_I = DOF_INDEX


def masses(P: Any) -> tuple[Any, ...]:
    """Mass or inertia of each rigid DOF [kg, kg m²], in the order of :data:`DOFS`."""
    return (P["m"], P["I"], P["m_f"], P["m_r"], P["m_r"], P["m_p"], P["m_p"], P["I_p"])


@dataclass(frozen=True, kw_only=True)
class MountData:
    """The data of one mount read from the parameters (floats or CasADi symbols).

    Attributes
    ----------
    name : str
        The mount's name.
    ex, ey : float or casadi
        Its axis e = (cos angle, sin angle).
    on_powertrain, on_frame : (float or casadi, float or casadi)
        Attachment points (a, b) on the powertrain and on the sprung mass,
        from each body's centre of mass [m].
    A : float or casadi
        Cross-section πD²/4 [m²].
    h : float or casadi
        Height along e [m].
    rho : float or casadi
        Density [kg/m³].
    law : tuple
        The material parameters of its law, E0 first (:data:`LAW_FIELDS`):
        (E0, E_alpha, E_beta, tau, alpha, beta) or (E0, E_inf, tau, alpha).
    law_name : str
        ``"two_fractional"`` or ``"fractional_zener"``.
    shift : float or casadi
        WLF shift factor a_T at the mount's temperature (1 at T_ref).
    """

    name: str
    ex: Any
    ey: Any
    on_powertrain: tuple[Any, Any]
    on_frame: tuple[Any, Any]
    A: Any
    h: Any
    rho: Any
    law: tuple[Any, ...]
    law_name: str = "two_fractional"
    shift: Any = 1.0

    @property
    def mass(self) -> Any:
        """m_e = ρ·A·h [kg]."""
        return self.rho * self.A * self.h

    def modulus(self, omega: Any) -> cc.C:
        """E(ω, T) = E_law(a_T·ω) as an (re, im) pair [Pa] (MODEL.md sections 3, 11)."""
        values = dict(zip(LAW_FIELDS[self.law_name], self.law))
        return law_modulus(self.law_name, values, self.shift * omega)

    def axial_stiffness(self, E: Any) -> Any:
        """A·E/h [N/m] for a modulus E (real, e.g. E0 or Re E(ω)) [Pa]."""
        return self.A * E / self.h


@dataclass(frozen=True, kw_only=True)
class Element:
    """One two-node element (module docstring).

    Attributes
    ----------
    name : str
        ``"front_suspension"``, ``"rear_suspension"``, ``"front_tyre"``,
        ``"rear_tyre"``, ``"swing_arm"`` or the mount's name.
    kind : str
        One of :data:`ELEMENT_KINDS`.
    g1, g2 : dict of int to coefficient
        Projections of the two ends on the rigid DOFs, ``{DOF index: c}``:
        q = Σ c·X[index]. End 1 is the sprung point of a suspension, the
        axle of a tyre, the rear axle of the swing arm and the powertrain
        point P of a mount; end 2 the axle, the road ({}), the pivot and the
        sprung point S.
    k, c : float or casadi
        Stiffness [N/m] and viscous damping [N s/m] of a spring element (0
        for a mount: its stiffness is its 2×2 block).
    road_lag : float or casadi, optional
        Tyres: the distance [m] behind the front contact where this tyre meets
        the road (0 front, wheelbase p rear); None otherwise.
    mount : MountData, optional
        The mount's data (mounts only).
    """

    name: str
    kind: str
    g1: dict[int, Any]
    g2: dict[int, Any]
    k: Any = 0.0
    c: Any = 0.0
    road_lag: Any = None
    mount: MountData | None = None

    @property
    def damped(self) -> bool:
        """Whether the element has a viscous damper (c is not the constant 0)."""
        return not (isinstance(self.c, (int, float)) and self.c == 0)

    def spring(self, omega: Any) -> cc.C:
        """Complex stiffness k + iωc of a spring element, as an (re, im) pair [N/m]."""
        return (self.k, omega * self.c) if self.damped else (self.k, 0.0)


def mount_data(P: Any, name: str) -> MountData:
    """The :class:`MountData` of mount ``name``."""
    pre = f"mounts.{name}."
    ang = P[pre + "angle"]
    D = P[pre + "D"]
    law = material_law(P.names, name)
    mat = pre + "material."
    shift = wlf_shift(P[pre + "temperature"], P[mat + "T_ref"], P[mat + "C1"], P[mat + "C2"])
    return MountData(name=name, ex=ca.cos(ang), ey=ca.sin(ang),
                     on_powertrain=(P[pre + "on_powertrain.x"], P[pre + "on_powertrain.y"]),
                     on_frame=(P[pre + "on_frame.x"], P[pre + "on_frame.y"]),
                     A=math.pi / 4 * D * D, h=P[pre + "h"], rho=P[pre + "material.rho"],
                     law=tuple(P[mat + k] for k in LAW_FIELDS[law]), law_name=law, shift=shift)


def mount_element(P: Any, name: str) -> Element:
    """Mount ``name``: q_P = e·u(P) on the powertrain, q_S = e·u(S) on the sprung mass."""
    m = mount_data(P, name)
    (a, b), (aS, bS) = m.on_powertrain, m.on_frame
    gP = {_I["x_p"]: m.ex, _I["y_p"]: m.ey, _I["gamma"]: a * m.ey - b * m.ex}
    gS = {_I["y"]: m.ey, _I["theta"]: aS * m.ey - bS * m.ex}
    return Element(name=name, kind="mount", g1=gP, g2=gS, mount=m)


def elements(P: Any, mounts: Iterable[str]) -> list[Element]:
    """Every element of the vehicle: suspensions, tyres, swing arm, then the ``mounts``.

    Parameters
    ----------
    P : ParameterView or GraphContext
        Parameter entries by name (floats or CasADi symbols).
    mounts : iterable of str
        The mount names, in the order of the assembly.
    """
    p, b = P["p"], P["b"]
    out = [Element(name=f"{side}_suspension", kind="suspension",
                   g1={_I["y"]: 1.0, _I["theta"]: x}, g2={_I[axle]: 1.0},
                   k=P[k], c=P[c])
           for side, x, axle, k, c in (("front", p - b, "y_f", "k_f", "c_f"),
                                       ("rear", -b, "y_r", "k_r", "c_r"))]
    out += [Element(name=f"{side}_tyre", kind="tyre", g1={_I[axle]: 1.0}, g2={},
                    k=P[k], c=P[c], road_lag=lag)
            for side, axle, k, c, lag in (("front", "y_f", "k_pf", "c_pf", 0.0),
                                          ("rear", "y_r", "k_pr", "c_pr", p))]
    # Swing arm: axial link from the rear axle to the pivot (−x_sa, −y_sa) on the powertrain.
    cphi, sphi = ca.cos(P["phi"]), ca.sin(P["phi"])
    out.append(Element(name="swing_arm", kind="swing_arm",
                       g1={_I["x_r"]: cphi, _I["y_r"]: sphi},
                       g2={_I["x_p"]: cphi, _I["y_p"]: sphi,
                           _I["gamma"]: P["y_sa"] * cphi - P["x_sa"] * sphi},
                       k=P["k_sa"]))
    out += [mount_element(P, name) for name in mounts]
    return out


def projection(g: dict[int, Any], dofs: Iterable[str]) -> list[Any]:
    """The coefficients of projection ``g`` on the named rigid ``dofs`` (0 where absent)."""
    return [g.get(_I[d], 0.0) for d in dofs]
