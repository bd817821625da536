"""The NLP of a design problem, built once on the model's CasADi graph.

:func:`build_nlp` turns a :class:`~mountopt.design.problem.DesignProblem` into

    min_x  J(x)   s.t.  lbg <= g(x) <= ubg,  lbx <= x <= ubx,

with x = (scaled design variables z, epigraph variables t, auxiliary
variables). The model is called as ``model.frf(n)`` with the MX parameter
vector p = c + S·v(z) (the non-design entries an NLP parameter ``"fixed"``, the
design entries the unscaled variables v), the very Function that gives the
numbers of :meth:`PlanarModel.frequency_response`. Objective terms are divided
by their baseline value, constraint rows by the baseline value of their metric,
both NLP parameters.

Every number that can change between solves is an NLP parameter, so the graph
(and the compiled-NLP cache key) holds none of them: the non-design vehicle
fields, the objective and row scales, the band-peak grids (``"grid.<scope>"``, and what
is computed from a grid alone: :attr:`NLP.derived`),
the speeds (``"speed.<scope>"``) and the excitation weights
(``"excitation.<scope>"``) of every metric, one scope per objective term
(``objective<k>.<name>``) and constraint (``constraint<i>.<label>``). The
numbers of one solve are an :class:`~mountopt.design.nlp_instance.NLPInstance`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from mountopt.design.constraints import Constraint
from mountopt.design.problem import DesignProblem
from mountopt.metrics.base import GraphContext, SampledPeak

__all__ = ["NLP", "RUNTIME_PARAMETERS", "build_nlp", "objective_scope", "constraint_scope",
           "working_rows"]

RUNTIME_PARAMETERS = ("fixed", "objective_scale", "constraint_scale")
"""NLP parameters set per solve from an NLPInstance (besides the metrics' speeds)."""


def objective_scope(k: int, metric: Any) -> str:
    """Scope of the run-time parameters of objective term ``k``."""
    return f"objective{k}.{metric.name}"


def constraint_scope(ci: int, con: Any) -> str:
    """Scope of the run-time parameters of constraint ``ci``."""
    return f"constraint{ci}.{con.label}"


@dataclass
class NLP:
    """The NLP of a design problem (numbers and the CasADi Function ``fun``)."""

    fun: ca.Function
    x0: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    x_names: list[str]
    g_names: list[str]
    blocks: list[tuple[Any, slice]]         # (constraint or ("epigraph", k), rows)
    param_slices: dict[str, slice]
    param_values: dict[str, np.ndarray]
    terms: list[dict[str, Any]]             # objective terms
    fun_scale: float
    baselines: list[float]                  # by constraint position (build vehicle)
    aux_slices: dict[int, slice]            # auxiliary variables, by constraint position
    row_scales: dict[int, float] = field(default_factory=dict)   # by constraint position
    default: Any = None                     # the NLPInstance without overrides (lazily)
    jac_g: Any = None                       # nlp_jac_g block by block (lazily, design.jacobian)
    points: dict[int, list[tuple[ca.Function, str, slice]]] = field(default_factory=dict)
    """Per block (position in :attr:`blocks`) of a band peak with pointwise stretches
    (:meth:`~mountopt.metrics.base.SampledPeak.point_samples`): for each stretch
    ``row(x, p, f) -> e``, its row at one grid point ``f`` (``p``: the leading entries of
    the NLP's p, all but the :attr:`derived` ones), the name of the grid parameter and the
    stretch's rows within the block."""
    working: dict[str, int] = field(default_factory=dict)
    """Grid keys of the epigraphs that take a working set of rows (``build_nlp(problem,
    working=True)``), with the size of their whole grid (their block has
    :func:`working_rows` rows)."""
    derived: dict[str, tuple[str, Any]] = field(default_factory=dict)
    """NLP parameters set from another one: name -> (source, fn), value fn(source's value)
    (:meth:`~mountopt.metrics.base.GraphContext.derived_parameter`: an excursion's cos/sin
    matrices of its time grid)."""
    _derived_memo: dict[tuple[str, bytes], np.ndarray] = field(default_factory=dict,
                                                               repr=False)

    def param_vector(self, values: dict[str, np.ndarray] | None = None) -> np.ndarray:
        vals = dict(self.param_values)
        vals.update(values or {})
        for name, (source, fn) in self.derived.items():
            if name not in (values or {}) and source in (values or {}):
                key = (name, np.asarray(vals[source], dtype=float).tobytes())
                if key not in self._derived_memo:
                    if len(self._derived_memo) > 64:
                        self._derived_memo.clear()
                    self._derived_memo[key] = np.ravel(fn(np.asarray(vals[source],
                                                                     dtype=float)))
                vals[name] = self._derived_memo[key]
        if not self.param_slices:
            return np.zeros(0)
        return np.concatenate([np.asarray(vals[k], dtype=float).ravel()
                               for k in self.param_slices])


def _tiles(stretches: list[slice], block: slice) -> bool:
    """Whether the stretches cover the block's rows in order, each once."""
    end = 0
    for rows in stretches:
        if rows.start != end or rows.stop <= rows.start:
            return False
        end = rows.stop
    return bool(stretches) and end == block.stop - block.start


def working_rows(metric: Any, n: int) -> int | None:
    """The rows at a time of the epigraph of an objective ``metric`` (or of the rows of a
    band-peak constraint on it) on a grid of ``n`` points (None: a row at every point):
    its ``working_rows`` when it is a pointwise band peak (row i depends on grid point i
    alone, so a subset of the grid gives the same rows; or within each stretch of its grid,
    :attr:`~mountopt.metrics.base.SampledPeak.stretchwise`) and that is fewer than ``n``."""
    rows = getattr(metric, "working_rows", None)
    if (rows is None or not isinstance(metric, SampledPeak)
            or not (metric.pointwise or metric.stretchwise) or rows >= n):
        return None
    return int(rows)


def _stretch_pick(counts: np.ndarray, whole: list[tuple[slice, Any]]) -> np.ndarray:
    """Indices into a grid whose stretches are ``whole`` (:meth:`point_samples`): ``counts``
    points of each, spread evenly over it (its end points included)."""
    return np.concatenate([rows.start + np.round(np.linspace(0, rows.stop - rows.start - 1,
                                                             c)).astype(int)
                           for (rows, _), c in zip(whole, counts)])


def build_nlp(problem: DesignProblem, working: bool = False) -> NLP:
    """The NLP of ``problem``, built on first use and kept in ``problem.cache``.

    ``working=True``: the NLP the solver runs, in which the epigraph of a band-peak
    objective with :func:`working_rows` (and a band-peak constraint's rows, ``Constraint``
    of such a metric) has that many rows, on a grid parameter of that size
    (:mod:`mountopt.design.working_set`; a constraint's only without ``scenarios``); the
    same NLP as the default one when no objective or constraint has. Its variables and
    other rows are those of the default NLP, and both are built in one pass on the same
    graph."""
    if problem.cache.nlp is None:
        problem.cache.nlp, problem.cache.working_nlp = _build(problem)
    return problem.cache.working_nlp if working else problem.cache.nlp


def _build(problem: DesignProblem) -> tuple[NLP, NLP]:
    """The NLP of ``problem`` and its working NLP (the same object without a working
    set)."""
    model = problem.model
    nz = len(problem.bound)
    n_p = len(problem.names)
    z = ca.MX.sym("z", nz)
    off = np.zeros(n_p)
    free = np.ones(n_p)
    rows_, cols_, vals_ = [], [], []
    for k, b in enumerate(problem.bound):
        for i, o, co in zip(b.index, b.offset, b.coef):
            off[i], free[i] = o, 0.0
            rows_.append(i)
            cols_.append(k)
            vals_.append(co)
    S = ca.DM(ca.Sparsity.triplet(n_p, nz, rows_, cols_), vals_)
    v = ca.vertcat(*[b.var.from_scaled(z[k]) for k, b in enumerate(problem.bound)])
    P_fixed = ca.MX.sym("fixed", n_p)
    s_obj = ca.MX.sym("objective_scale", len(problem.terms))
    s_con = ca.MX.sym("constraint_scale", len(problem.constraints))
    # p = offsets + (non-design entries of "fixed") + S·v: no vehicle number in the graph
    p = ca.DM(off) + ca.DM(free) * P_fixed + ca.mtimes(S, v)
    ctx = GraphContext(model, p)
    x_names = list(problem.variable_names)
    lbz = np.array([float(b.var.to_scaled(b.var.lower)) for b in problem.bound])
    ubz = np.array([float(b.var.to_scaled(b.var.upper)) for b in problem.bound])
    # objective
    t_syms, J, terms = [], 0.0, []
    g_expr, lbg, ubg, g_names, blocks = [], [], [], [], []
    point_rows: dict[int, list[tuple[Any, ca.MX, str, slice]]] = {}
    # blocks of the working NLP that differ: {block: (rows, grid symbol, its default, row
    # at one point, the point's symbol)}
    work_blocks: dict[int, tuple[ca.MX, ca.MX, np.ndarray, ca.MX, ca.MX]] = {}
    reduced: dict[str, int] = {}
    work_keys: dict[int, str] = {}      # the grid key of each block in work_blocks
    work_points: dict[int, list[tuple[Any, ca.MX, str, slice]]] = {}   # stretchwise ones
    for k, (w, m) in enumerate(problem.terms):
        base = float(m.numeric(model, problem.p0))
        sc = abs(base) if base != 0 else 1.0
        term = {"weight": w, "metric": m, "scale": sc, "baseline": base}
        with ctx.scope(objective_scope(k, m)):
            if isinstance(m, SampledPeak):
                key = f"grid.{objective_scope(k, m)}"
                t = ca.MX.sym(f"t{k}")
                grid = np.asarray(m.sample_grid(model), dtype=float)
                n = int(grid.size)
                term["n_grid"] = n
                f = m.grid_parameter(ctx, key)
                f1 = ca.MX.sym(f"{key}.point")           # the same rows at one grid point
                point_rows[len(blocks)] = [(sample(f1) / s_obj[k] ** 2 - t**2, f1, key, rows)
                                           for rows, sample in m.point_samples(ctx)]
                e = m.samples(ctx, f) / s_obj[k] ** 2 - t**2
                rows_at_a_time = working_rows(m, n)
                if rows_at_a_time:         # the working NLP's rows: evenly spread until chosen
                    reduced[key] = n
                    work_keys[len(blocks)] = key
                    f_w = ca.MX.sym(key, rows_at_a_time)
                    f1_w = ca.MX.sym(f"{key}.point")
                    pick = np.round(np.linspace(0, n - 1, rows_at_a_time)).astype(int)
                    if m.pointwise:
                        e1_w = m.samples(ctx, f1_w) / s_obj[k] ** 2 - t**2
                    else:               # a row at one point per stretch of the working grid
                        e1_w = None
                        pick = _stretch_pick(m.working_counts(model, rows_at_a_time),
                                             m.point_samples(ctx))
                        work_points[len(blocks)] = [
                            (sample(f1_w) / s_obj[k] ** 2 - t**2, f1_w, key, rows)
                            for rows, sample in m.point_samples(ctx, rows_at_a_time)]
                    work_blocks[len(blocks)] = (m.samples(ctx, f_w) / s_obj[k] ** 2 - t**2, f_w,
                                                grid[pick], e1_w, f1_w)
                start = sum(int(ca.MX(x).numel()) for x in g_expr)
                g_expr.append(e)
                lbg.append(np.full(n, -np.inf))
                ubg.append(np.zeros(n))
                g_names += [f"{m.name}.epigraph[{i}]" for i in range(n)]
                blocks.append((("epigraph", k), slice(start, start + n)))
                term.update(t_index=nz + len(t_syms), grid_key=key)
                t_syms.append(t)
                x_names.append(f"t[{m.name}]")
                J = J + w * t
            else:
                J = J + w * m.symbolic(ctx) / s_obj[k]
        terms.append(term)
    baselines: list[float] = []
    aux_syms, aux_slices, row_scales = [], {}, {}
    n_x = nz + len(t_syms)
    for ci, con in enumerate(problem.constraints):
        base = con.baseline(model, problem.p0)
        baselines.append(base)
        if isinstance(con, Constraint):
            row_scales[ci] = con.scale(base)
        key = f"grid.{constraint_scope(ci, con)}"
        aux = None
        if con.n_aux:
            aux = ca.MX.sym(f"aux{ci}", con.n_aux)
            aux_syms.append(aux)
            aux_slices[ci] = slice(n_x, n_x + con.n_aux)
            n_x += con.n_aux
            x_names += con.aux_names()
        with ctx.scope(constraint_scope(ci, con)):
            if isinstance(con, Constraint):
                # the raw metric rows (a baseline of 1 gives scale 1), divided by the row
                # scale as an NLP parameter: the graph holds no vehicle number
                e = con.rows(ctx, 1.0, key, aux)[0]
                lo, hi, names = con.row_bounds(model, base)
            else:
                e, lo, hi, names = con.rows(ctx, base, key, aux)
            if isinstance(con, Constraint) and isinstance(con.metric, SampledPeak):
                f1 = ca.MX.sym(f"{key}.point")
                point_rows[len(blocks)] = [
                    (sample(f1) / con.scale(1.0) ** 2 / s_con[ci] ** 2, f1, key, rows)
                    for rows, sample in con.metric.point_samples(ctx)]
                n = len(names)
                # a band-peak constraint on a working set of its rows (a plain problem
                # only: the robust solve grows and lifts the objective copies' sets alone;
                # a stretchwise metric's constraint rows: not yet)
                rows_at_a_time = (None if problem.scenarios or not con.metric.pointwise
                                  else working_rows(con.metric, n))
                if rows_at_a_time:
                    reduced[key] = n
                    work_keys[len(blocks)] = key
                    f_w = ca.MX.sym(key, rows_at_a_time)
                    f1_w = ca.MX.sym(f"{key}.point")
                    grid = np.asarray(con.metric.sample_grid(model), dtype=float)
                    pick = np.round(np.linspace(0, n - 1, rows_at_a_time)).astype(int)
                    rs = con.scale(1.0) ** 2 * s_con[ci] ** 2
                    work_blocks[len(blocks)] = (con.metric.samples(ctx, f_w) / rs, f_w,
                                                grid[pick],
                                                con.metric.samples(ctx, f1_w) / rs, f1_w)
        if isinstance(con, Constraint):
            e = e / s_con[ci] ** 2 if isinstance(con.metric, SampledPeak) else e / s_con[ci]
        start = sum(int(ca.MX(x).numel()) for x in g_expr)
        g_expr.append(e)
        lbg.append(lo)
        ubg.append(hi)
        g_names += names
        blocks.append((con, slice(start, start + len(names))))
    x = ca.vertcat(z, *t_syms, *aux_syms)
    # the parameters set from others (NLP.derived) last: the result's lam_p leaves them out
    derived = [k for k in ctx.nlp_parameters if k in ctx.derived]
    pkeys = [k for k in ctx.nlp_parameters if k not in ctx.derived]
    psyms = ([ctx.nlp_parameters[k][0] for k in pkeys] + [P_fixed, s_obj, s_con]
             + [ctx.nlp_parameters[k][0] for k in derived])
    pvals = {k: ctx.nlp_parameters[k][1] for k in pkeys + derived}
    pkeys += [*RUNTIME_PARAMETERS, *derived]
    pvals["fixed"] = problem.p0.copy()
    pvals["objective_scale"] = np.array([t["scale"] for t in terms])
    pvals["constraint_scale"] = np.array([row_scales.get(ci, 1.0)
                                          for ci in range(len(problem.constraints))])
    n_t = len(t_syms)
    n_aux = n_x - nz - n_t
    common = dict(x0=np.zeros(n_x), lbx=np.r_[lbz, np.zeros(n_t), np.full(n_aux, -np.inf)],
                  ubx=np.r_[ubz, np.full(n_t, np.inf), np.full(n_aux, np.inf)],
                  x_names=x_names, terms=terms,
                  fun_scale=(terms[0]["scale"] / terms[0]["weight"]
                             if len(terms) == 1 and terms[0]["weight"] != 0 else 1.0),
                  baselines=baselines, aux_slices=aux_slices, row_scales=row_scales,
                  derived=dict(ctx.derived))

    def assemble(g_parts: list[Any], sizes: list[int], psym: list[ca.MX],
                 stretches: dict[int, list[tuple[Any, ca.MX, str, slice]]],
                 values: dict[str, np.ndarray], working: dict[str, int]) -> NLP:
        """The NLP of the rows ``g_parts`` (one per block, ``sizes`` rows each) on the
        parameters ``psym`` (in the order of ``pkeys``)."""
        offs, slices = 0, {}
        for key, sym in zip(pkeys, psym):
            slices[key] = slice(offs, offs + int(sym.numel()))
            offs += int(sym.numel())
        P = ca.vertcat(*psym)
        g = ca.vertcat(*g_parts) if g_parts else ca.MX(0, 1)
        fun = ca.Function("nlp", [x, P], [J, g], ["x", "p"], ["f", "g"])
        # a row at one point takes p without the derived parameters (its leading entries):
        # the map of its Jacobian over the grid copies its p once per point
        P_rows = ca.vertcat(*psym[:len(psym) - len(derived)]) if derived else P
        bounds, names, starts, lo, hi = [], [], np.cumsum([0, *sizes]), [], []
        for b, (owner, sl) in enumerate(blocks):
            bounds.append((owner, slice(int(starts[b]), int(starts[b + 1]))))
            if b in work_blocks and working and not isinstance(owner, tuple):
                names += [f"{owner.label}[{i}]" for i in range(sizes[b])]
                lo.append(np.full(sizes[b], -np.inf))
                hi.append(np.full(sizes[b], ubg[b][0]))
            elif b in work_blocks and working:
                m = terms[owner[1]]["metric"]
                names += [f"{m.name}.epigraph[{i}]" for i in range(sizes[b])]
                lo.append(np.full(sizes[b], -np.inf))
                hi.append(np.zeros(sizes[b]))
            else:
                names += g_names[sl]
                lo.append(lbg[b])
                hi.append(ubg[b])
        points = {b: [(ca.Function("row_at_point", [x, P_rows, f1], [e1], ["x", "p", "f"],
                                   ["e"]), key, rows) for e1, f1, key, rows in st]
                  for b, st in stretches.items()
                  if _tiles([rows for *_, rows in st], bounds[b][1])}
        return NLP(fun=fun, lbg=np.concatenate(lo) if lo else np.zeros(0),
                   ubg=np.concatenate(hi) if hi else np.zeros(0), g_names=names,
                   blocks=bounds, param_slices=slices, param_values=values, points=points,
                   working=working, **common)

    sizes = [sl.stop - sl.start for _, sl in blocks]
    nlp = assemble(g_expr, sizes, psyms, point_rows, pvals, {})
    if not work_blocks:
        return nlp, nlp
    # the working NLP: the same graph, the working epigraphs on their own grid symbols
    wsyms, wvals = list(psyms), dict(pvals)
    for b, (_e, f_w, default, _e1, _f1) in work_blocks.items():
        wsyms[pkeys.index(work_keys[b])] = f_w
        wvals[work_keys[b]] = default
    wrows = dict(point_rows)
    for b, (_e, f_w, _d, e1, f1) in work_blocks.items():
        wrows[b] = work_points.get(b) or [(e1, f1, work_keys[b], slice(0, int(f_w.numel())))]
    work = assemble([work_blocks[b][0] if b in work_blocks else g for b, g in
                     enumerate(g_expr)],
                    [int(work_blocks[b][1].numel()) if b in work_blocks else n_b
                     for b, n_b in enumerate(sizes)], wsyms, wrows, wvals, reduced)
    return nlp, work
