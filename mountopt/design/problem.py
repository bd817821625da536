"""Design problems and their NLP on the model's CasADi graph.

A :class:`DesignProblem` binds design variables
(:class:`~mountopt.design.variables.DesignVariable`), an objective and constraints
to a vehicle and builds the NLP

    min_x  J(x)   s.t.  lbg <= g(x) <= ubg,  lbx <= x <= ubx,

with x = (scaled design variables z, epigraph variables t). The model is
called as ``model.frf(n)`` with the MX parameter vector
p = c + S·v(z) (the baseline vector with the design entries replaced by the
unscaled variables v), the very Function that gives the numbers of
:meth:`PlanarModel.frequency_response`.

Scaling of the variables: :mod:`mountopt.design.variables`. Objective terms are
divided by their baseline value, constraint rows by the baseline value of
their metric.

Run-time variants of the built NLP without a rebuild (``fixed=`` and
``limits=`` overrides, :meth:`DesignProblem.instance`, :class:`NLPInstance`):
:mod:`mountopt.design.nlp_instance`. :meth:`DesignProblem.numeric_nlp` is the numeric
twin of the NLP (no MX graph).

The names of :mod:`mountopt.design.variables` and :mod:`mountopt.design.nlp_instance` stay
importable from here.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from mountopt.design import nlp_instance as _runtime
from mountopt.design.constraints import Constraint, MountSystemModeBounds
from mountopt.design.nlp_instance import RUNTIME_PARAMETERS as RUNTIME_PARAMETERS
from mountopt.design.nlp_instance import NLPInstance as NLPInstance
from mountopt.design.nlp_instance import constraint_sides as constraint_sides
from mountopt.design.nlp_instance import limit_keys as limit_keys
from mountopt.design.nlp_instance import limit_map as limit_map
from mountopt.design.nlp_instance import limit_value as limit_value
from mountopt.design.nlp_instance import parameter_index as parameter_index
from mountopt.design.variables import TIES as TIES
from mountopt.design.variables import Bound as Bound
from mountopt.design.variables import DesignError as DesignError
from mountopt.design.variables import DesignVariable as DesignVariable
from mountopt.design.variables import match_paths as match_paths
from mountopt.design.variables import resolve_path as resolve_path
from mountopt.metrics.base import BandPeak, GraphContext, Metric
from mountopt.physics.model import PlanarModel
from mountopt.vehicle.params import ParameterError, Vehicle, flatten, unflatten

__all__ = ["DesignError", "DesignVariable", "DesignProblem", "NLP", "NLPInstance"]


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
    baselines: dict[int, float]             # by id of constraint (build vehicle)
    aux_slices: dict[int, slice]            # auxiliary variables of a constraint, by id
    row_scales: dict[int, float] = field(default_factory=dict)   # by id of constraint
    default: NLPInstance | None = None      # the instance without overrides

    def param_vector(self, values: dict[str, np.ndarray] | None = None) -> np.ndarray:
        vals = dict(self.param_values)
        vals.update(values or {})
        if not self.param_slices:
            return np.zeros(0)
        return np.concatenate([np.asarray(vals[k], dtype=float).ravel()
                               for k in self.param_slices])


@dataclass
class DesignProblem:
    """A mount design problem on a vehicle.

    Parameters
    ----------
    vehicle : Vehicle
        The baseline design (its numbers are the "before" of every table).
    variables : sequence of DesignVariable
    objective : Metric or sequence of (weight, Metric)
        One metric, or a weighted sum of metrics each divided by its baseline
        value. :class:`~mountopt.metrics.base.BandPeak` metrics enter in epigraph
        form.
    constraints : sequence of Constraint or MountSystemModeBounds
    mount_model, n_elements
        Passed to :class:`~mountopt.physics.model.PlanarModel`.
    name : str
    """

    vehicle: Vehicle
    variables: Sequence[DesignVariable]
    objective: Any
    constraints: Sequence[Any] = ()
    mount_model: Any = "chain"
    n_elements: Any = 80
    name: str = "design"
    _model: PlanarModel | None = field(default=None, init=False, repr=False)
    _nlp: NLP | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.vehicle, Vehicle):
            raise DesignError(f"DesignProblem: vehicle must be a Vehicle; got {self.vehicle!r}.")
        self.variables = tuple(self.variables)
        if not self.variables:
            raise DesignError("DesignProblem: give at least one DesignVariable.")
        self.constraints = tuple(self.constraints)
        for c in self.constraints:
            if not isinstance(c, (Constraint, MountSystemModeBounds)):
                raise DesignError(f"DesignProblem: constraints must be Constraint or "
                                  f"MountSystemModeBounds objects; got {c!r}.")
        if isinstance(self.objective, Metric):
            self.terms = [(1.0, self.objective)]
        else:
            try:
                self.terms = [(float(w), m) for w, m in self.objective]
            except (TypeError, ValueError):
                raise DesignError("DesignProblem: objective must be a Metric or a sequence of "
                                  "(weight, Metric) pairs.") from None
            if not self.terms or any(not isinstance(m, Metric) for _, m in self.terms):
                raise DesignError("DesignProblem: objective must be a Metric or a non-empty "
                                  "sequence of (weight, Metric) pairs.")
        self.names, self.p0 = flatten(self.vehicle)
        self.bound = [resolve_path(v, self.names, self.p0) for v in self.variables]
        seen: dict[int, str] = {}
        for b in self.bound:
            for i in b.index:
                if i in seen:
                    raise DesignError(f"DesignVariable {b.var.label!r}: field {self.names[i]!r} "
                                      f"is already driven by {seen[i]!r}.")
                seen[i] = b.var.label
        labels = [b.var.label for b in self.bound]
        if len(set(labels)) != len(labels):
            raise DesignError(f"DesignProblem: variable names must be unique; got {labels}.")
        for b in self.bound:               # every value in the bounds must be a valid vehicle
            for v in (b.var.lower, b.var.upper):
                try:
                    self.vehicle_at({b.var.label: v})
                except ParameterError as err:
                    raise DesignError(f"DesignVariable {b.var.label!r}: at its bound {v!r} the "
                                      f"vehicle is invalid: {err}") from None

    # ---------------------------------------------------------------- numbers
    @property
    def model(self) -> PlanarModel:
        if self._model is None:
            self._model = PlanarModel(self.vehicle, mount_model=self.mount_model,
                                      n_elements=self.n_elements)
        return self._model

    @property
    def variable_names(self) -> list[str]:
        return [b.var.label for b in self.bound]

    def initial_values(self) -> dict[str, float]:
        return {b.var.label: b.initial for b in self.bound}

    def parameters(self, values: dict[str, float] | np.ndarray,
                   base: np.ndarray | None = None) -> np.ndarray:
        """Full flat parameter vector for design values (dict by name, or array in order).

        ``base`` is the vector of the non-design entries (default :attr:`p0`;
        :attr:`NLPInstance.p0` for a solve with ``fixed=`` overrides)."""
        if not isinstance(values, dict):
            values = dict(zip(self.variable_names, np.asarray(values, dtype=float).ravel()))
        p = (self.p0 if base is None else np.asarray(base, dtype=float)).copy()
        for b in self.bound:
            v = float(values.get(b.var.label, b.initial))
            p[list(b.index)] = np.asarray(b.offset) + np.asarray(b.coef) * v
        return p

    def vehicle_at(self, values: dict[str, float] | np.ndarray,
                   base: np.ndarray | None = None) -> Vehicle:
        """The validated Vehicle for design values (raises ParameterError if invalid)."""
        return unflatten(self.vehicle, self.parameters(values, base))

    def design_values(self, z: np.ndarray, clip: bool = True) -> dict[str, float]:
        """Physical design values from the scaled vector z (first entries of x).

        With ``clip``, values are clipped to the bounds (the round trip
        v -> z -> v may leave a bound by an ulp); finite differences need
        ``clip=False``."""
        out = {b.var.label: float(b.var.from_scaled(z[k])) for k, b in enumerate(self.bound)}
        if clip:
            out = {b.var.label: float(np.clip(out[b.var.label], b.var.lower, b.var.upper))
                   for b in self.bound}
        return out

    # ---------------------------------------------------------------- the NLP
    def nlp(self) -> NLP:
        """Build (once) the NLP on the model's graph."""
        if self._nlp is None:
            self._nlp = self._build()
        return self._nlp

    def _build(self) -> NLP:
        model = self.model
        nz = len(self.bound)
        n_p = len(self.names)
        z = ca.MX.sym("z", nz)
        off = np.zeros(n_p)
        free = np.ones(n_p)
        rows_, cols_, vals_ = [], [], []
        for k, b in enumerate(self.bound):
            for i, o, co in zip(b.index, b.offset, b.coef):
                off[i], free[i] = o, 0.0
                rows_.append(i)
                cols_.append(k)
                vals_.append(co)
        S = ca.DM(ca.Sparsity.triplet(n_p, nz, rows_, cols_), vals_)
        v = ca.vertcat(*[b.var.from_scaled(z[k]) for k, b in enumerate(self.bound)])
        P_fixed = ca.MX.sym("fixed", n_p)
        s_obj = ca.MX.sym("objective_scale", len(self.terms))
        s_con = ca.MX.sym("constraint_scale", len(self.constraints))
        # p = offsets + (non-design entries of "fixed") + S·v: no vehicle number in the graph
        p = ca.DM(off) + ca.DM(free) * P_fixed + ca.mtimes(S, v)
        ctx = GraphContext(model, p)
        x_names = list(self.variable_names)
        lbz = np.array([float(b.var.to_scaled(b.var.lower)) for b in self.bound])
        ubz = np.array([float(b.var.to_scaled(b.var.upper)) for b in self.bound])
        # objective
        t_syms, J, terms = [], 0.0, []
        g_expr, lbg, ubg, g_names, blocks = [], [], [], [], []
        for k, (w, m) in enumerate(self.terms):
            ctx_scope = ctx.scope(f"objective{k}.{m.name}")
            ctx_scope.__enter__()
            base = float(m.numeric(model, self.p0))
            sc = abs(base) if base != 0 else 1.0
            term = {"weight": w, "metric": m, "scale": sc, "baseline": base}
            if isinstance(m, BandPeak):
                key = f"grid.objective{k}.{m.name}"
                t = ca.MX.sym(f"t{k}")
                f = m.grid_parameter(ctx, key)
                e = m.samples(ctx, f) / s_obj[k] ** 2 - t**2
                n = m.n_frequencies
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
            ctx_scope.__exit__(None, None, None)
            terms.append(term)
        baselines, aux_syms, aux_slices, row_scales = {}, [], {}, {}
        n_x = nz + len(t_syms)
        for ci, con in enumerate(self.constraints):
            base = con.baseline(model, self.p0)
            baselines[id(con)] = base
            if isinstance(con, Constraint):
                row_scales[id(con)] = con.scale(base)
            key = f"grid.constraint{ci}.{con.label}"
            aux = None
            if con.n_aux:
                aux = ca.MX.sym(f"aux{ci}", con.n_aux)
                aux_syms.append(aux)
                aux_slices[id(con)] = slice(n_x, n_x + con.n_aux)
                n_x += con.n_aux
                x_names += con.aux_names()
            with ctx.scope(f"constraint{ci}.{con.label}"):
                e, lo, hi, names = con.rows(ctx, base, key, aux)
                if isinstance(con, Constraint):
                    # the raw metric rows (a baseline of 1 gives scale 1), divided by the row
                    # scale as an NLP parameter: the graph holds no vehicle number
                    e = con.rows(ctx, 1.0, key, aux)[0]
            if isinstance(con, Constraint):
                e = e / s_con[ci] ** 2 if isinstance(con.metric, BandPeak) else e / s_con[ci]
            start = sum(int(ca.MX(x).numel()) for x in g_expr)
            g_expr.append(e)
            lbg.append(lo)
            ubg.append(hi)
            g_names += names
            blocks.append((con, slice(start, start + len(names))))
        x = ca.vertcat(z, *t_syms, *aux_syms)
        pkeys = list(ctx.nlp_parameters)
        psyms = [ctx.nlp_parameters[k][0] for k in pkeys] + [P_fixed, s_obj, s_con]
        pvals = {k: ctx.nlp_parameters[k][1] for k in pkeys}
        pkeys += list(RUNTIME_PARAMETERS)
        pvals["fixed"] = self.p0.copy()
        pvals["objective_scale"] = np.array([t["scale"] for t in terms])
        pvals["constraint_scale"] = np.array([row_scales.get(id(c), 1.0)
                                              for c in self.constraints])
        offs, param_slices = 0, {}
        for k, sym in zip(pkeys, psyms):
            param_slices[k] = slice(offs, offs + int(sym.numel()))
            offs += int(sym.numel())
        P = ca.vertcat(*psyms)
        g = ca.vertcat(*g_expr) if g_expr else ca.MX(0, 1)
        fun = ca.Function("nlp", [x, P], [J, g], ["x", "p"], ["f", "g"])
        n_t = len(t_syms)
        fun_scale = (terms[0]["scale"] / terms[0]["weight"]
                     if len(terms) == 1 and terms[0]["weight"] != 0 else 1.0)
        n_aux = n_x - nz - n_t
        nlp = NLP(fun=fun, x0=np.zeros(n_x),
                  lbx=np.r_[lbz, np.zeros(n_t), np.full(n_aux, -np.inf)],
                  ubx=np.r_[ubz, np.full(n_t, np.inf), np.full(n_aux, np.inf)],
                  lbg=np.concatenate(lbg) if lbg else np.zeros(0),
                  ubg=np.concatenate(ubg) if ubg else np.zeros(0),
                  x_names=x_names, g_names=g_names, blocks=blocks,
                  param_slices=param_slices, param_values=pvals, terms=terms,
                  fun_scale=fun_scale, baselines=baselines, aux_slices=aux_slices,
                  row_scales=row_scales)
        self._nlp = nlp
        try:
            nlp.default = _runtime.assemble_instance(
                self, nlp, {}, {}, self.p0, self.vehicle, list(self.constraints),
                [baselines[id(c)] for c in self.constraints],
                np.array([t["scale"] for t in terms]))
        except BaseException:
            self._nlp = None
            raise
        nlp.x0 = nlp.default.x0.copy()
        return nlp

    # ---------------------------------------------------------------- run-time variants
    def __getstate__(self) -> dict[str, Any]:
        """Pickle without the model and the NLP (CasADi graphs; rebuilt lazily)."""
        state = dict(self.__dict__)
        state["_model"] = None
        state["_nlp"] = None
        state.pop("_solvers", None)
        return state

    def fixed_names(self) -> list[str]:
        """Names of the parameters that ``fixed=`` may override (not driven by a variable)."""
        driven = {i for b in self.bound for i in b.index}
        return [n for i, n in enumerate(self.names) if i not in driven]

    def limit_labels(self) -> list[str]:
        """Keys that ``limits=`` accepts (see :meth:`instance`)."""
        return list(limit_map(self.constraints))

    def fixed_vector(self, fixed: Mapping[str, float] | None) -> tuple[dict[str, float],
                                                                        np.ndarray]:
        """(expanded overrides, full parameter vector) for ``fixed`` overrides.

        Names may contain ``*`` wildcards (one name segment). Raises DesignError
        for an unknown name or one driven by a design variable; values are
        validated by building the vehicle (ParameterError)."""
        return _runtime.fixed_vector(self, fixed)

    def instance(self, fixed: Mapping[str, float] | None = None,
                 limits: Mapping[str, float] | None = None) -> NLPInstance:
        """The numbers of one solve with run-time overrides (no rebuild).

        Parameters
        ----------
        fixed : dict, optional
            ``{parameter name: value}`` [SI] of non-design parameters
            (:meth:`fixed_names`; ``*`` wildcards allowed).
        limits : dict, optional
            ``{constraint label: value}``: the number given to the constraint,
            i.e. the upper bound of :func:`~mountopt.design.constraints.at_most`, the
            lower bound of ``at_least`` [metric unit]: the constraint's own
            ``upper`` / ``lower`` field. For a relative constraint that is the
            multiple r of the baseline, bound = r·baseline
            (``not_worse_than(m, 0.05)`` has r = 1.05). A two-sided constraint
            takes ``"label.lower"`` / ``"label.upper"`` (accepted for any
            constraint). :class:`~mountopt.design.constraints.MountSystemModeBounds` frequencies
            are compiled into the graph: rebuild the problem to change them.

        Raises
        ------
        DesignError
            Unknown or design-driven parameter, unknown limit label, or a
            limit the constraint cannot take.
        ParameterError
            The overridden vehicle is invalid.
        """
        return _runtime.instance(self, fixed, limits)

    def start_point(self, inst: NLPInstance, x: np.ndarray, margin: float = 1.001,
                    grids: Mapping[str, np.ndarray] | None = None,
                    aux: bool = True) -> np.ndarray:
        """x with the epigraph variables t set to ``margin``·(grid peak)/scale at its
        design (feasible), and (``aux``) the auxiliary variables to their start values."""
        return _runtime.start_point(self, inst, x, margin, grids, aux)

    # ---------------------------------------------------------------- numeric twin
    def numeric_nlp(self, x: np.ndarray, grids: dict[str, np.ndarray] | None = None,
                    instance: NLPInstance | None = None) -> tuple[float, np.ndarray]:
        """(J, g) of the NLP at x through PlanarModel.frequency_response (no MX graph).

        The independent path of the KKT check and of the verification;
        ``instance`` gives the run-time overrides (default: none).
        """
        nlp = self.nlp()
        inst = nlp.default if instance is None else instance
        vals = dict(nlp.param_values)
        vals.update(grids or {})
        x = np.asarray(x, dtype=float).ravel()
        nz = len(self.bound)
        p = self.parameters(self.design_values(x[:nz], clip=False), inst.p0)
        model = self.model
        J = 0.0
        g = np.zeros(len(nlp.g_names))
        for k, term in enumerate(nlp.terms):
            m, w, s = term["metric"], term["weight"], inst.term_scales[k]
            if isinstance(m, BandPeak):
                J += w * x[term["t_index"]]
            else:
                J += w * m.numeric(model, p) / s
        for owner, sl in nlp.blocks:
            if isinstance(owner, tuple):
                term = nlp.terms[owner[1]]
                m, s = term["metric"], inst.term_scales[owner[1]]
                samples = m.numeric_samples(model, p, vals[term["grid_key"]])
                g[sl] = samples / s**2 - x[term["t_index"]] ** 2
            else:
                key = _grid_key(self, owner)
                aux = x[nlp.aux_slices[id(owner)]] if id(owner) in nlp.aux_slices else None
                ci = parameter_index(self.constraints, owner)
                g[sl] = inst.constraints[ci].numeric_rows(model, p, inst.baselines[ci],
                                                          vals.get(key), aux)
        return float(J), g


def _grid_key(problem: DesignProblem, con: Any) -> str:
    return f"grid.constraint{parameter_index(problem.constraints, con)}.{con.label}"
