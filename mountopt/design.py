"""Design variables and design problems, and their NLP on the model's CasADi graph.

A :class:`DesignVariable` addresses fields of the flat parameter vector by
name (:func:`mountopt.params.parameter_names`), with wildcards and ties. A
:class:`DesignProblem` binds variables, an objective and constraints to a
vehicle and builds the NLP

    min_x  J(x)   s.t.  lbg <= g(x) <= ubg,  lbx <= x <= ubx,

with x = (scaled design variables z, epigraph variables t). The model is
called as ``model.frf(n)`` with the MX parameter vector
p = c + S·v(z) (the baseline vector with the design entries replaced by the
unscaled variables v), the very Function that gives the numbers of
:meth:`PlanarModel.frequency_response`.

Scaling: ``"log"``: v = v_ref·exp(z), v_ref = sqrt(lower·upper), for moduli
and geometry that span decades; ``"linear"``: v = lower + (upper − lower)·z,
z in [0, 1]; a float s: v = s·z. Objective terms are divided by their
baseline value, constraint rows by the baseline value of their metric.

Run-time variants without a rebuild: the non-design entries of the parameter
vector are the NLP parameter ``"fixed"`` (the whole flat vector; the
entries a design variable drives are masked out), and the objective scales
are the NLP parameter ``"objective_scale"``. :meth:`DesignProblem.instance`
turns overrides ``fixed={name: value}`` and ``limits={label: value}`` into
the numbers of one solve (:class:`NLPInstance`: the parameter values, lbg /
ubg, the start point), recomputing at the overridden vehicle everything that
a rebuilt problem would compute from its baseline (relative-constraint
baselines, objective scales, start values of t and of the auxiliary
variables) and the constraint row scales (NLP parameter
``"constraint_scale"``). The NLP of a solve with overrides is then the very
NLP of the rebuilt problem, number for number, and the graph holds no number
of the vehicle but the tie offsets of the design variables: its hash (the
compiled-NLP cache key) does not depend on ``fixed`` values.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from .constraints import Constraint, ModeBounds
from .model import PlanarModel
from .objectives import BandPeak, GraphContext, Metric
from .params import ParameterError, Vehicle, flatten, unflatten

__all__ = ["DesignError", "DesignVariable", "DesignProblem", "NLP", "NLPInstance"]

_TIES = ("equal", "shift", "scale")
_RUNTIME_PARAMETERS = ("fixed", "objective_scale", "constraint_scale")
"""NLP parameters set per solve from an :class:`NLPInstance` (the others are grids)."""


class DesignError(ParameterError):
    """A design variable or problem is ill-posed (the message names the path)."""


@dataclass(frozen=True)
class DesignVariable:
    """One optimisation variable driving one or more fields of the vehicle.

    Parameters
    ----------
    path : str
        Flat parameter name, e.g. ``"mounts.front_vertical.D"``; ``*`` matches
        one name segment (``"mounts.*.material.E0"``: every mount's E0).
    lower, upper : float
        Bounds of the variable [SI unit of the field].
    initial : float, optional
        Start value; default the vehicle's value of the first matched field.
    scale : {"log", "linear"} or float
        How the optimiser sees it (module docstring). ``"log"`` needs lower > 0.
    ties : sequence of str
        More paths (wildcards allowed) driven by the same variable.
    tie : {"equal", "shift", "scale"}
        How the driven fields follow the variable v (the value of the first
        field): ``"equal"``: each field = v; ``"shift"``: each field =
        its baseline + (v − v_baseline) (positions moved together);
        ``"scale"``: each field = its baseline·v/v_baseline.
    name : str, optional
        Name in results (default ``path``).
    """

    path: str
    lower: float
    upper: float
    initial: float | None = None
    scale: str | float = "log"
    ties: tuple[str, ...] = ()
    tie: str = "equal"
    name: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "ties", tuple(self.ties))
        lo, hi = float(self.lower), float(self.upper)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise DesignError(f"DesignVariable {self.path!r}: bounds must be finite with "
                              f"lower < upper; got [{self.lower!r}, {self.upper!r}].")
        if self.tie not in _TIES:
            raise DesignError(f"DesignVariable {self.path!r}: tie must be one of {_TIES}; "
                              f"got {self.tie!r}.")
        if isinstance(self.scale, str):
            if self.scale not in ("log", "linear"):
                raise DesignError(f"DesignVariable {self.path!r}: scale must be 'log', "
                                  f"'linear' or a positive number; got {self.scale!r}.")
            if self.scale == "log" and lo <= 0:
                raise DesignError(f"DesignVariable {self.path!r}: scale='log' needs lower > 0; "
                                  f"got lower = {lo!r}. Use scale='linear'.")
        elif not (isinstance(self.scale, (int, float)) and math.isfinite(self.scale)
                  and self.scale > 0):
            raise DesignError(f"DesignVariable {self.path!r}: scale must be 'log', 'linear' "
                              f"or a positive number; got {self.scale!r}.")
        if self.initial is not None:
            self._check_initial(float(self.initial))

    def _check_initial(self, x: float) -> None:
        if not (math.isfinite(x) and self.lower <= x <= self.upper):
            raise DesignError(f"DesignVariable {self.label!r}: initial value {x!r} lies outside "
                              f"the bounds [{self.lower!r}, {self.upper!r}].")

    @property
    def label(self) -> str:
        return self.name or self.path

    @classmethod
    def position(cls, mount: str, axis: str, lower: float, upper: float,
                 initial: float | None = None, name: str | None = None) -> DesignVariable:
        """Move a mount's powertrain and frame attachment points together along ``axis``.

        The variable is the powertrain point's coordinate [m]; the frame point
        moves by the same amount (``tie="shift"``, linear scale).
        """
        if axis not in ("x", "y"):
            raise DesignError(f"DesignVariable.position: axis must be 'x' or 'y'; got {axis!r}.")
        return cls(f"mounts.{mount}.on_powertrain.{axis}", lower, upper, initial,
                   scale="linear", ties=(f"mounts.{mount}.on_frame.{axis}",), tie="shift",
                   name=name or f"{mount}.{axis}")

    # ---------------------------------------------------------------- scaling
    def to_scaled(self, v: Any) -> Any:
        """z from the physical value v."""
        if self.scale == "log":
            return np.log(np.asarray(v, dtype=float) / math.sqrt(self.lower * self.upper))
        if self.scale == "linear":
            return (np.asarray(v, dtype=float) - self.lower) / (self.upper - self.lower)
        return np.asarray(v, dtype=float) / float(self.scale)

    def from_scaled(self, z: Any) -> Any:
        """Physical value v from z (numbers or CasADi)."""
        if self.scale == "log":
            lib = ca if isinstance(z, (ca.MX, ca.SX)) else np
            return math.sqrt(self.lower * self.upper) * lib.exp(z)
        if self.scale == "linear":
            return self.lower + (self.upper - self.lower) * z
        return float(self.scale) * z

    def dv_dz(self, v: float) -> float:
        """Derivative of the physical value with respect to the scaled one."""
        if self.scale == "log":
            return float(v)
        if self.scale == "linear":
            return self.upper - self.lower
        return float(self.scale)


def _match(pattern: str, names: Sequence[str]) -> list[str]:
    rx = re.compile("^" + ".".join("[^.]+" if s == "*" else re.escape(s)
                                   for s in pattern.split(".")) + "$")
    return [n for n in names if rx.match(n)]


@dataclass(frozen=True)
class _Bound:
    """A design variable resolved against the parameter vector."""

    var: DesignVariable
    index: tuple[int, ...]          # driven entries of p
    offset: tuple[float, ...]       # p_j = offset_j + coef_j·v
    coef: tuple[float, ...]
    initial: float
    baseline: float


def _resolve(var: DesignVariable, names: list[str], p0: np.ndarray) -> _Bound:
    paths = []
    for pat in (var.path, *var.ties):
        hit = _match(pat, names)
        if not hit:
            close = difflib.get_close_matches(pat, names, n=3, cutoff=0.6)
            hint = f" Did you mean {close}?" if close else ""
            raise DesignError(f"DesignVariable {var.label!r}: path {pat!r} matches no "
                              f"parameter of the vehicle.{hint} Parameter names are those of "
                              "mountopt.params.parameter_names(vehicle).")
        paths += [h for h in hit if h not in paths]
    idx = tuple(names.index(n) for n in paths)
    base = p0[list(idx)]
    ref = float(base[0])
    if var.tie == "equal":
        off, coef = np.zeros(len(idx)), np.ones(len(idx))
        if var.initial is None and np.ptp(base) > 1e-12 * max(1.0, float(np.max(np.abs(base)))):
            raise DesignError(f"DesignVariable {var.label!r}: the fields {paths} have different "
                              f"baseline values {base.tolist()}; tie='equal' would change the "
                              "baseline. Give initial=..., or tie='shift' / 'scale'.")
    elif var.tie == "shift":
        off, coef = base - ref, np.ones(len(idx))
    else:
        if ref == 0:
            raise DesignError(f"DesignVariable {var.label!r}: tie='scale' needs a non-zero "
                              f"baseline value of {paths[0]!r}.")
        off, coef = np.zeros(len(idx)), base / ref
    init = ref if var.initial is None else float(var.initial)
    var._check_initial(init)
    return _Bound(var, idx, tuple(off.tolist()), tuple(coef.tolist()), init, ref)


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
        value. :class:`~mountopt.objectives.BandPeak` metrics enter in epigraph
        form.
    constraints : sequence of Constraint or ModeBounds
    mount_model, n_elements
        Passed to :class:`~mountopt.model.PlanarModel`.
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
            if not isinstance(c, (Constraint, ModeBounds)):
                raise DesignError(f"DesignProblem: constraints must be Constraint or ModeBounds "
                                  f"objects; got {c!r}.")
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
        self.bound = [_resolve(v, self.names, self.p0) for v in self.variables]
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
            e, lo, hi, names = con.rows(ctx, base, key, aux)
            if isinstance(con, Constraint):
                # the raw metric rows (a baseline of 1 gives scale 1), divided by the row
                # scale as an NLP parameter: the graph holds no vehicle number
                e = con.rows(ctx, 1.0, key, aux)[0]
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
        pkeys += list(_RUNTIME_PARAMETERS)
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
            nlp.default = self._instance(nlp, {}, {}, self.p0, self.vehicle,
                                         list(self.constraints),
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
        return list(_limit_map(self.constraints))

    def fixed_vector(self, fixed: Mapping[str, float] | None) -> tuple[dict[str, float],
                                                                        np.ndarray]:
        """(expanded overrides, full parameter vector) for ``fixed`` overrides.

        Names may contain ``*`` wildcards (one name segment). Raises DesignError
        for an unknown name or one driven by a design variable; values are
        validated by building the vehicle (ParameterError)."""
        out: dict[str, float] = {}
        p = self.p0.copy()
        if not fixed:
            return out, p
        driven = {self.names[i]: b.var.label for b in self.bound for i in b.index}
        for pat, val in fixed.items():
            hit = _match(str(pat), self.names)
            if not hit:
                close = difflib.get_close_matches(str(pat), self.names, n=3, cutoff=0.6)
                hint = f" Did you mean {close}?" if close else ""
                raise DesignError(f"fixed: {pat!r} matches no parameter of the vehicle.{hint} "
                                  "Names are those of mountopt.params.parameter_names(vehicle).")
            for n in hit:
                if n in driven:
                    raise DesignError(f"fixed: {n!r} is driven by the design variable "
                                      f"{driven[n]!r}; fixed= overrides only non-design "
                                      "parameters (change the variable's bounds instead).")
                try:
                    fv = float(val)
                except (TypeError, ValueError):
                    raise DesignError(f"fixed: the value of {pat!r} must be a real number [SI]; "
                                      f"got {val!r}.") from None
                out[n] = fv
                p[self.names.index(n)] = fv
        return out, p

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
            i.e. the upper bound of :func:`~mountopt.constraints.at_most`, the
            lower bound of ``at_least`` [metric unit]: the constraint's own
            ``upper`` / ``lower`` field. For a relative constraint that is the
            multiple r of the baseline, bound = r·baseline
            (``not_worse_than(m, 0.05)`` has r = 1.05). A two-sided constraint
            takes ``"label.lower"`` / ``"label.upper"`` (accepted for any
            constraint). :class:`~mountopt.constraints.ModeBounds` frequencies
            are compiled into the graph: rebuild the problem to change them.

        Raises
        ------
        DesignError
            Unknown or design-driven parameter, unknown limit label, or a
            limit the constraint cannot take.
        ParameterError
            The overridden vehicle is invalid.
        """
        nlp = self.nlp()
        if not fixed and not limits and nlp.default is not None:
            return nlp.default
        fx, p0 = self.fixed_vector(fixed)
        vehicle = unflatten(self.vehicle, p0) if fx else self.vehicle
        if fx:
            for b in self.bound:
                for val in (b.var.lower, b.var.upper):
                    try:
                        self.vehicle_at({b.var.label: val}, p0)
                    except ParameterError as err:
                        raise DesignError(f"fixed: with {fx} the vehicle is invalid at the "
                                          f"bound {val!r} of {b.var.label!r}: {err}") from None
        cons = list(self.constraints)
        lmap = _limit_map(self.constraints)
        given: dict[tuple[int, str], float] = {}
        for key, val in (limits or {}).items():
            if key not in lmap:
                mb = [c.label for c in self.constraints if isinstance(c, ModeBounds)]
                extra = (f" ModeBounds {mb} take no run-time limits (their frequencies are "
                         "part of the graph): rebuild the problem with "
                         "dataclasses.replace(mode_bounds, f_min=...)." if mb else "")
                raise DesignError(f"limits: unknown constraint label {key!r}; labels are "
                                  f"{_limit_keys(self.constraints)} (or 'label.lower' / "
                                  f"'label.upper').{extra}")
            ci, side = lmap[key]
            if ci < 0:
                raise DesignError(f"limits: the label {key!r} names several constraints; give "
                                  "them distinct names (name=...).")
            try:
                val = float(val)
            except (TypeError, ValueError):
                raise DesignError(f"limits: the value of {key!r} must be a real number; got "
                                  f"{val!r}.") from None
            con = cons[ci]
            given[(ci, side)] = val
            if val == _limit_value(con, side):
                continue
            if isinstance(con.metric, BandPeak) and val <= 0:
                raise DesignError(f"limits: {key!r} bounds a band peak (>= 0); its upper bound "
                                  f"must be > 0; got {val!r}"
                                  + (" (a multiple of the baseline)." if con.relative else "."))
            try:
                cons[ci] = dataclasses.replace(con, **{side: val})
            except ParameterError as err:
                raise DesignError(f"limits: {key!r} = {val!r} is not a valid bound: "
                                  f"{err}") from None
        model = self.model
        bases = [c.baseline(model, p0) if fx else nlp.baselines[id(c0)]
                 for c, c0 in zip(cons, self.constraints)]
        scales = np.array([t["scale"] for t in nlp.terms])
        if fx:
            for k, t in enumerate(nlp.terms):
                base = float(t["metric"].numeric(model, p0))
                scales[k] = abs(base) if base != 0 else 1.0
        return self._instance(nlp, fx, given, p0, vehicle, cons, bases, scales)

    def _instance(self, nlp: NLP, fixed: dict[str, float],
                  given: Mapping[tuple[int, str], float],
                  p0: np.ndarray, vehicle: Vehicle, cons: list[Any], bases: list[float],
                  scales: np.ndarray) -> NLPInstance:
        lbg, ubg = nlp.lbg.copy(), nlp.ubg.copy()
        row_scales = np.ones(len(cons))
        for (owner, sl) in nlp.blocks:
            if not isinstance(owner, Constraint):
                continue
            ci = _index(self.constraints, owner)
            con = cons[ci]
            s = row_scales[ci] = con.scale(bases[ci])
            lo, hi = con.bounds(bases[ci])
            if isinstance(con.metric, BandPeak):
                ubg[sl] = (hi / s) ** 2
            else:
                lbg[sl] = -np.inf if lo is None else lo / s
                ubg[sl] = np.inf if hi is None else hi / s
        lmap = _limit_map(cons)
        eff = {k: given.get(lmap[k], _limit_value(cons[lmap[k][0]], lmap[k][1]))
               for k in _limit_keys(cons) if lmap[k][0] >= 0}
        nz = len(self.bound)
        z0 = np.array([float(b.var.to_scaled(b.initial)) for b in self.bound])
        inst = NLPInstance(fixed=dict(fixed), limits=eff, p0=p0, vehicle=vehicle,
                           constraints=tuple(cons), baselines=tuple(float(b) for b in bases),
                           term_scales=np.asarray(scales, dtype=float),
                           row_scales=row_scales,
                           fun_scale=(float(scales[0]) / nlp.terms[0]["weight"]
                                      if len(nlp.terms) == 1 and nlp.terms[0]["weight"] != 0
                                      else 1.0),
                           lbg=lbg, ubg=ubg, x0=np.zeros(len(nlp.x_names)))
        inst.x0[:nz] = z0
        inst.x0 = self.start_point(inst, inst.x0, margin=1.001)
        return inst

    def start_point(self, inst: NLPInstance, x: np.ndarray, margin: float = 1.001,
                    grids: Mapping[str, np.ndarray] | None = None,
                    aux: bool = True) -> np.ndarray:
        """x with the epigraph variables t set to ``margin``·(grid peak)/scale at its
        design (feasible), and (``aux``) the auxiliary variables to their start values."""
        nlp = self.nlp()
        x = np.array(x, dtype=float)
        nz = len(self.bound)
        p = self.parameters(self.design_values(x[:nz]), inst.p0)
        for k, term in enumerate(nlp.terms):
            if "t_index" in term:
                grid = None if grids is None else grids.get(term["grid_key"])
                x[term["t_index"]] = margin * term["metric"].numeric(
                    self.model, p, grid) / inst.term_scales[k]
        if aux:
            for con in self.constraints:
                if id(con) in nlp.aux_slices:
                    x[nlp.aux_slices[id(con)]] = con.aux_start(self.model, p)
        return x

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
                ci = _index(self.constraints, owner)
                g[sl] = inst.constraints[ci].numeric_rows(model, p, inst.baselines[ci],
                                                          vals.get(key), aux)
        return float(J), g


def _grid_key(problem: DesignProblem, con: Any) -> str:
    return f"grid.constraint{_index(problem.constraints, con)}.{con.label}"


def _index(items: Sequence[Any], obj: Any) -> int:
    """Position of ``obj`` in ``items`` by identity (equal constraints may repeat)."""
    for i, c in enumerate(items):
        if c is obj:
            return i
    raise ValueError(f"{obj!r} is not one of the problem's constraints")


def _sides(con: Any) -> list[str]:
    return [s for s in ("lower", "upper") if getattr(con, s) is not None]


def _limit_keys(cons: Sequence[Any]) -> list[str]:
    """The keys of the effective limits: ``label`` (one-sided) or ``label.lower/upper``."""
    out = []
    for c in cons:
        if isinstance(c, Constraint):
            sides = _sides(c)
            out += [c.label] if len(sides) == 1 else [f"{c.label}.{s}" for s in sides]
    return out


def _limit_map(cons: Sequence[Any]) -> dict[str, tuple[int, str]]:
    """Accepted limit keys -> (constraint index or -1 if ambiguous, side)."""
    out: dict[str, tuple[int, str]] = {}
    for ci, c in enumerate(cons):
        if not isinstance(c, Constraint):
            continue
        sides = _sides(c)
        keys = [(f"{c.label}.{s}", s) for s in sides]
        if len(sides) == 1:
            keys.insert(0, (c.label, sides[0]))
        for k, side in keys:
            out[k] = (-1, side) if k in out else (ci, side)
    return out


def _limit_value(con: Constraint, side: str) -> float:
    """The constraint's own bound ``side`` (a multiple of the baseline if relative)."""
    return float(getattr(con, side))


@dataclass
class NLPInstance:
    """The numbers of one solve of a built NLP: run-time overrides applied.

    Attributes
    ----------
    fixed : dict
        Overridden parameters {name: value} [SI] (wildcards expanded).
    limits : dict
        Effective limit of every Constraint by key (:meth:`DesignProblem.instance`).
    p0 : numpy.ndarray
        Baseline flat parameter vector with the overrides (value of NLP parameter
        ``"fixed"``).
    vehicle : Vehicle
        The overridden baseline vehicle.
    constraints : tuple
        The constraints with their effective limits (same order as the problem's).
    baselines : tuple of float
        Each constraint's metric at :attr:`vehicle` (relative bounds refer to it).
    term_scales : numpy.ndarray
        Objective scales (each term's baseline at :attr:`vehicle`; NLP parameter
        ``"objective_scale"``).
    row_scales : numpy.ndarray
        Row scale of each constraint (its baseline at :attr:`vehicle`; NLP
        parameter ``"constraint_scale"``; 1 for ModeBounds).
    fun_scale : float
        result.fun = fun_scale · (NLP objective).
    lbg, ubg : numpy.ndarray
        Row bounds.
    x0 : numpy.ndarray
        Default start point (variables' initial values; t, aux at that design).
    """

    fixed: dict[str, float]
    limits: dict[str, float]
    p0: np.ndarray
    vehicle: Vehicle
    constraints: tuple[Any, ...]
    baselines: tuple[float, ...]
    term_scales: np.ndarray
    row_scales: np.ndarray
    fun_scale: float
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray

    def parameter_values(self) -> dict[str, np.ndarray]:
        """Values of the NLP parameters ``"fixed"``, ``"objective_scale"`` and
        ``"constraint_scale"``."""
        return {"fixed": self.p0, "objective_scale": self.term_scales,
                "constraint_scale": self.row_scales}
