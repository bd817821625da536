"""One NLP over every scenario of a design problem (robust design).

The plain NLP of :func:`mountopt.design.nlp.build_nlp`, f_s, g_s = F(x_s, P_s),
is mapped over the scenarios (``Function.map``: one graph, one compile). Its
copies share the design variables z and have their own epigraph and auxiliary
variables; copy s sees the design z_s = z (or, for a part tolerance of a design
field, the scaled variable a·v + b) and the fixed-parameter vector P_s of its
scenario. With ``aggregate="worst"`` the NLP is

    min_{z, y_s, T}  T   s.t.  f_s(z_s, y_s) <= T,  lbg_s <= g_s(z_s, y_s) <= ubg_s  (all s)

(with one scenario simply min f_1), with ``"mean"`` or weights min Σ w_s f_s.
Every objective is divided by the *nominal* objective scale, so the scenarios'
objectives are comparable.

What is mapped is the plain NLP cut to the rows the objective copies impose: a
nominal-only constraint (the mode band of ``robust_hf``) and its auxiliary
variables are left out of the map, and the extra nominal copy evaluates a
Function of its own rows only, without the band peaks' frequency responses.
:attr:`RobustNLP.jac_g` is the constraint Jacobian assembled the same way: each
copy's own, block by block as for the plain NLP (:mod:`mountopt.design.jacobian`),
mapped, times d(copy x)/d(robust x). It equals CasADi's Jacobian of the whole
robust g (tested to 1e-12) and is what the compiled NLP uses
(:func:`~mountopt.design.compiled.compiled_nlp` ``overrides``): 75 ms at
``robust_hf``'s full size against 159 ms for CasADi's own Jacobian of the
seven mapped copies; six times the plain ``hf_force`` Jacobian (12.6 ms).

A constraint named in ``problem.nominal_only`` is imposed only at the nominal
vehicle (a scenario without any change, or an extra nominal copy that carries
only those rows). Relative constraints refer to the baseline design in the
scenario's non-design parameters.

:func:`robust_instance` gives the numbers of one solve (per-copy
NLPInstance, bounds, start point, parameter vector); :func:`robust_numeric`
is the numeric twin (per copy :func:`~mountopt.design.nlp_instance.numeric_nlp`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from mountopt.design.jacobian import (
    group_jacobians,
    merge_groups,
    row_groups,
    rows_function,
    rows_jacobian,
)
from mountopt.design.limits import parameter_index
from mountopt.design.nlp import build_nlp
from mountopt.design.nlp_instance import NLPInstance, instance, numeric_nlp, start_point
from mountopt.design.problem import DesignProblem
from mountopt.errors import DesignError, ParameterError

__all__ = ["Copy", "RobustNLP", "RobustInstance", "build_robust_nlp", "robust_instance",
           "robust_numeric", "scaled_design", "copy_x", "parameter_vector", "NOMINAL"]

NOMINAL = "(nominal)"
"""Name of the extra copy that carries the nominal-only constraints."""


@dataclass
class Copy:
    """One copy of the plain NLP inside the robust one.

    Attributes
    ----------
    name : str
        The scenario's name (:data:`NOMINAL` for the extra nominal copy).
    fixed : dict
        Its ``fixed=`` overrides.
    design : dict
        ``{variable label: (a, b)}`` part tolerances.
    objective : bool
        Whether its objective enters the robust objective.
    rows : numpy.ndarray
        Indices of the plain NLP's rows it imposes.
    unused : numpy.ndarray
        Indices (into the plain x) of its epigraph / auxiliary variables that
        appear in no imposed row (fixed at their start values).
    x_index : numpy.ndarray
        Indices into the robust x of its non-design variables.
    g_slice : slice
        Its rows in the robust g.
    """

    name: str
    fixed: dict[str, float]
    design: dict[str, tuple[float, float]]
    objective: bool
    rows: np.ndarray
    unused: np.ndarray
    x_index: np.ndarray
    g_slice: slice


@dataclass
class RobustNLP:
    """The robust NLP: the CasADi Function and its structure."""

    fun: ca.Function
    copies: list[Copy]
    x_names: list[str]
    g_names: list[str]
    t_index: int | None          # the epigraph variable T of "worst" (None: none)
    epigraph_rows: slice         # rows f_s - T <= 0 (objective copies, in order)
    weights: np.ndarray | None   # per objective copy (None: worst)
    nz: int
    shared: int | None = None    # the epigraph variable t shared by the copies (or None)
    jac_g: ca.Function | None = None   # (x, p) -> (g, dg/dx), assembled copy by copy


def scaled_design(var: Any, z: Any, a: float, b: float) -> Any:
    """The scaled value of a·v + b for the scaled value z of ``var`` (numbers or MX)."""
    if a == 1.0 and b == 0.0:
        return z
    if var.scale == "log" and b == 0.0:
        return z + math.log(a)
    v = a * var.from_scaled(z) + b
    if var.scale == "log":
        lib = ca if isinstance(z, (ca.MX, ca.SX)) else np
        return lib.log(v / math.sqrt(var.lower * var.upper))
    if var.scale == "linear":
        return (v - var.lower) / (var.upper - var.lower)
    return v / float(var.scale)


def _copies(problem: DesignProblem) -> list[tuple[str, dict, dict, bool, bool]]:
    """(name, fixed, design, objective, nominal) of every copy."""
    out = [(r.name, r.fixed, r.design, True, r.is_nominal) for r in problem.resolved]
    if problem.nominal_only and not any(r.is_nominal for r in problem.resolved):
        out.append((NOMINAL, {}, {}, False, True))      # the only copy without objective
    return out


def build_robust_nlp(problem: DesignProblem, working: bool = False) -> RobustNLP:
    """The robust NLP of ``problem`` (with scenarios), built once, in ``problem.cache``;
    ``working=True``: the one IPOPT runs, on the working plain NLP
    (``build_nlp(problem, working=True)``: band-peak epigraphs on working sets of rows,
    :mod:`mountopt.design.working_set`)."""
    if not problem.scenarios:
        raise DesignError("build_robust_nlp: the problem has no scenarios.")
    if problem.cache.robust_nlp is None:
        problem.cache.robust_nlp = _build(problem, build_nlp(problem))
    if not working:
        return problem.cache.robust_nlp
    if problem.cache.robust_working is None:
        work = build_nlp(problem, working=True)
        problem.cache.robust_working = (problem.cache.robust_nlp if work is build_nlp(problem)
                                        else _build(problem, work))
    return problem.cache.robust_working


def _build(problem: DesignProblem, nlp: Any) -> RobustNLP:
    nz, nx1 = len(problem.bound), len(nlp.x_names)
    ny = nx1 - nz
    n_p1 = int(nlp.fun.size1_in(1))
    specs = _copies(problem)
    C = len(specs)
    obj_cols = [j for j, s in enumerate(specs) if s[3]]
    worst = problem.scenario_weights is None
    # one band-peak term, worst case: the copies share its epigraph variable t (max over
    # scenarios and frequencies in one epigraph); otherwise T over the copies' objectives
    t_pos = [t["t_index"] for t in nlp.terms if "t_index" in t]
    share = worst and len(nlp.terms) == 1 and len(t_pos) == 1 and len(obj_cols) > 1
    use_t = worst and not share and len(obj_cols) > 1
    x_names = list(nlp.x_names[:nz])
    index = []
    shared = None
    if share:
        shared = nz + C * ny
    for j, (name, *_rest) in enumerate(specs):
        idx = nz + j * ny + np.arange(ny)
        if share and specs[j][3]:
            idx[t_pos[0] - nz] = shared
        index.append(idx)
        x_names += [f"{name}:{n}" for n in nlp.x_names[nz:]]
    if share:
        x_names.append(f"{nlp.x_names[t_pos[0]]}[all scenarios]")
    if use_t:
        x_names.append("T[worst]")
    x = ca.MX.sym("x", len(x_names))
    P = ca.MX.sym("p", n_p1 * C)
    cols = []
    for j, (_name, _, design, _, _) in enumerate(specs):
        zs = [scaled_design(b.var, x[k], *design.get(b.var.label, (1.0, 0.0)))
              for k, b in enumerate(problem.bound)]
        cols.append(ca.vertcat(*zs, *[x[int(i)] for i in index[j]]))
    rows_of, unused_of = zip(*[_copy_rows(problem, nlp, objective, nominal)
                               for (_n, _f, _d, objective, nominal) in specs])
    # the objective copies through one mapped Function of the union of their rows (the
    # nominal-only rows, e.g. the mode band, and their auxiliary variables left out); a
    # copy without objective (the extra nominal one) through a Function of its own rows,
    # without the band peaks' frequency responses
    Pm = ca.reshape(P, n_p1, C)
    union = np.unique(np.concatenate([rows_of[j] for j in obj_cols]))
    mapped = rows_function(nlp, union)
    X_obj = ca.horzcat(*[cols[j] for j in obj_cols])
    n_obj = len(obj_cols)
    F_obj, G_obj = mapped.map(n_obj)(X_obj, Pm[:, obj_cols])
    # the Jacobian the same way: each copy's own, block by block (design.jacobian), mapped,
    # then the chain rule to the robust x (d cols_j / dx: a selection, the design part
    # shifted or scaled by a part tolerance)
    groups = row_groups(nlp, union)
    j_fwd, j_rev = group_jacobians(nlp, groups)
    Gf, Jf = j_fwd.map(n_obj)(X_obj, Pm[:, obj_cols])
    F2_obj, Gr, JF_obj, Jr = j_rev.map(n_obj)(X_obj, Pm[:, obj_cols])
    column = {j: k for k, j in enumerate(obj_cols)}
    F = {j: F_obj[column[j]] for j in obj_cols}
    dcol = {j: ca.jacobian(cols[j], x) for j in range(C)}

    def copy_block(M: Any, j: int) -> Any:      # copy j's block of a mapped Jacobian
        k = column[j]
        return ca.mtimes(M[:, k * nx1:(k + 1) * nx1], dcol[j])

    def copy_rows(j: int) -> tuple[Any, Any]:   # copy j's g and Jacobian over the union
        k = column[j]
        return merge_groups(groups, Gf[:, k], copy_block(Jf, j), Gr[:, k], copy_block(Jr, j))

    g_parts, g_names, jac_parts, g2_parts = [], [], [], []   # g2: g in the Jacobian Function
    if use_t:
        T = x[len(x_names) - 1]
        g_parts.append(ca.vertcat(*[F[j] - T for j in obj_cols]))
        g2_parts.append(ca.vertcat(*[F2_obj[column[j]] - T for j in obj_cols]))
        jac_parts.append(ca.vertcat(*[copy_block(JF_obj, j) for j in obj_cols])
                         - ca.jacobian(ca.repmat(T, len(obj_cols), 1), x))
        g_names += [f"{specs[j][0]}:objective<=T" for j in obj_cols]
    n_epi = len(g_names)
    copies = []
    for j, (name, fixed, design, objective, _nominal) in enumerate(specs):
        rows = rows_of[j]
        start = n_epi + sum(c.rows.size for c in copies)
        if rows.size and objective:
            sel = [int(k) for k in np.searchsorted(union, rows)]
            g_parts.append(G_obj[sel, column[j]])
            g_j, jac_j = copy_rows(j)
            g2_parts.append(g_j[sel])
            jac_parts.append(jac_j[sel, :])
        elif rows.size:
            g_parts.append(rows_function(nlp, rows)(cols[j], Pm[:, j])[1])
            g_own, j_own = rows_jacobian(nlp, rows, "copy_jacobian_own")(cols[j], Pm[:, j])
            g2_parts.append(g_own)
            jac_parts.append(ca.mtimes(j_own, dcol[j]))
        g_names += [f"{name}:{nlp.g_names[r]}" for r in rows]
        copies.append(Copy(name=name, fixed=dict(fixed), design=dict(design),
                           objective=objective, rows=rows, unused=unused_of[j],
                           x_index=index[j], g_slice=slice(start, start + rows.size)))
    weights = problem.scenario_weights
    if use_t:
        J = x[len(x_names) - 1]
    elif share:       # w·t, as the plain NLP's objective, without a pass through the map
        J = nlp.terms[0]["weight"] * x[shared]
    elif worst:
        J = F[obj_cols[0]]
    else:
        J = sum(float(w) * F[j] for w, j in zip(weights, obj_cols))
    g = ca.vertcat(*g_parts) if g_parts else ca.MX(0, 1)
    fun = ca.Function("nlp", [x, P], [J, g], ["x", "p"], ["f", "g"])
    jac = ca.vertcat(*jac_parts) if jac_parts else ca.MX(0, x.numel())
    g2 = ca.vertcat(*g2_parts) if g2_parts else ca.MX(0, 1)
    jac_g = ca.Function("nlp_jac_g", [x, P], [g2, jac], ["x", "p"], ["g", "jac_g_x"])
    return RobustNLP(fun=fun, copies=copies, x_names=x_names, g_names=g_names,
                     t_index=len(x_names) - 1 if use_t else None,
                     epigraph_rows=slice(0, n_epi), weights=weights, nz=nz, shared=shared,
                     jac_g=jac_g)


def _copy_rows(problem: DesignProblem, nlp: Any, objective: bool, nominal: bool
               ) -> tuple[np.ndarray, np.ndarray]:
    """(rows of the plain NLP a copy imposes, its epigraph / auxiliary variables that
    appear in none of them) for a copy with or without objective, nominal or not."""
    nz, nx1, ng1 = len(problem.bound), len(nlp.x_names), len(nlp.g_names)
    keep = np.zeros(ng1, dtype=bool)
    used = np.zeros(nx1, dtype=bool)
    used[:nz] = True
    for owner, sl in nlp.blocks:
        if isinstance(owner, tuple):
            on = objective
        else:
            on = nominal if owner.label in problem.nominal_only else objective
            ci = parameter_index(problem.constraints, owner)
            if on and ci in nlp.aux_slices:
                used[nlp.aux_slices[ci]] = True
        keep[sl] = on
    for term in nlp.terms:
        if "t_index" in term and objective:
            used[term["t_index"]] = True
    return np.flatnonzero(keep), np.flatnonzero(~used)


@dataclass
class RobustInstance:
    """The numbers of one robust solve.

    Attributes
    ----------
    insts : list of NLPInstance
        Per copy (objective scales and fun_scale those of the nominal instance).
    nominal : NLPInstance
        The nominal instance (run-time ``fixed`` / ``limits`` only).
    lbx, ubx, lbg, ubg, x0 : numpy.ndarray
        Bounds and start point of the robust NLP.
    """

    insts: list[NLPInstance]
    nominal: NLPInstance
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray

    @property
    def fun_scale(self) -> float:
        return self.nominal.fun_scale


def _scenario_instance(problem: DesignProblem, name: str, fixed: Mapping[str, float],
                       limits: Any) -> NLPInstance:
    try:
        return instance(problem, fixed, limits)
    except (DesignError, ParameterError) as err:
        raise type(err)(f"scenario {name!r}: {err}") from None


def copy_x(problem: DesignProblem, rnlp: RobustNLP, j: int, x: np.ndarray) -> np.ndarray:
    """The plain-NLP x of copy ``j`` from the robust x (design part tolerances applied)."""
    c = rnlp.copies[j]
    zs = [float(scaled_design(b.var, x[k], *c.design.get(b.var.label, (1.0, 0.0))))
          for k, b in enumerate(problem.bound)]
    return np.r_[zs, x[c.x_index]]


def robust_instance(problem: DesignProblem, fixed: Mapping[str, float] | None = None,
                    limits: Mapping[str, float] | None = None,
                    z0: np.ndarray | None = None) -> RobustInstance:
    """The numbers of one robust solve (run-time ``fixed`` / ``limits`` apply to every
    scenario; a scenario's own values win). ``z0``: the start design (scaled)."""
    rnlp = build_robust_nlp(problem)
    nlp = build_nlp(problem)
    fixed = dict(fixed or {})
    nominal = instance(problem, fixed or None, limits)
    insts = []
    for c in rnlp.copies:
        inst = _scenario_instance(problem, c.name, {**fixed, **c.fixed}, limits)
        insts.append(dataclasses.replace(inst, term_scales=nominal.term_scales,
                                         fun_scale=nominal.fun_scale))
    nz = rnlp.nz
    n = len(rnlp.x_names)
    x0 = np.zeros(n)
    x0[:nz] = nominal.x0[:nz] if z0 is None else z0
    lbx, ubx = np.zeros(n), np.zeros(n)
    lbx[:nz], ubx[:nz] = nlp.lbx[:nz], nlp.ubx[:nz]
    lbg = [np.full(rnlp.epigraph_rows.stop, -np.inf)]
    ubg = [np.zeros(rnlp.epigraph_rows.stop)]
    fvals = []
    for j, (c, inst) in enumerate(zip(rnlp.copies, insts)):
        xj = start_point(problem, inst, copy_x(problem, rnlp, j, x0), clip=False)
        prev = x0[rnlp.shared] if rnlp.shared is not None else 0.0
        x0[c.x_index] = xj[nz:]
        if rnlp.shared is not None:
            x0[rnlp.shared] = max(prev, x0[rnlp.shared])
        lbx[c.x_index], ubx[c.x_index] = nlp.lbx[nz:], nlp.ubx[nz:]
        lbx[c.x_index[c.unused - nz]] = ubx[c.x_index[c.unused - nz]] = xj[c.unused]
        lbg.append(inst.lbg[c.rows])
        ubg.append(inst.ubg[c.rows])
        if c.objective:
            fvals.append(numeric_nlp(problem, xj, None, inst)[0])
    orphan = np.setdiff1d(np.arange(nz, n), np.concatenate([c.x_index for c in rnlp.copies]
                                                          + [np.array([-1])]))
    orphan = orphan[(orphan != rnlp.t_index) & (orphan != rnlp.shared)]
    x0[orphan] = lbx[orphan] = ubx[orphan] = 0.0    # a copy's own t replaced by the shared one
    if rnlp.t_index is not None:
        x0[rnlp.t_index] = 1.001 * max(fvals)
        lbx[rnlp.t_index], ubx[rnlp.t_index] = -np.inf, np.inf
    return RobustInstance(insts=insts, nominal=nominal, lbx=lbx, ubx=ubx,
                          lbg=np.concatenate(lbg), ubg=np.concatenate(ubg), x0=x0)


def parameter_vector(problem: DesignProblem, rinst: RobustInstance,
                     grids: list[dict[str, np.ndarray]]) -> np.ndarray:
    """The robust NLP's parameter vector: each copy's plain vector, one after the other."""
    nlp = build_nlp(problem)
    return np.concatenate([nlp.param_vector({**g, **inst.parameter_values()})
                           for g, inst in zip(grids, rinst.insts)])


def robust_numeric(problem: DesignProblem, x: np.ndarray, grids: list[dict[str, np.ndarray]],
                   rinst: RobustInstance) -> tuple[float, np.ndarray]:
    """(J, g) of the robust NLP at x through the numeric twin of each copy (no MX graph)."""
    rnlp = build_robust_nlp(problem)
    x = np.asarray(x, dtype=float).ravel()
    fs, gs = [], []
    for j, (c, inst) in enumerate(zip(rnlp.copies, rinst.insts)):
        f, g = numeric_nlp(problem, copy_x(problem, rnlp, j, x), grids[j], inst)
        if c.objective:
            fs.append(f)
        gs.append(g[c.rows])
    if rnlp.t_index is not None:
        T = x[rnlp.t_index]
        return float(T), np.concatenate([np.array(fs) - T, *gs])
    if rnlp.weights is None:
        return float(fs[0]), np.concatenate(gs)
    return float(np.dot(rnlp.weights, fs)), np.concatenate(gs)
