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
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from .constraints import Constraint, ModeBounds
from .model import PlanarModel
from .objectives import BandPeak, GraphContext, Metric
from .params import ParameterError, Vehicle, flatten, unflatten

__all__ = ["DesignError", "DesignVariable", "DesignProblem", "NLP"]

_TIES = ("equal", "shift", "scale")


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
    baselines: dict[int, float]             # by id of constraint
    aux_slices: dict[int, slice]            # auxiliary variables of a constraint, by id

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

    def parameters(self, values: dict[str, float] | np.ndarray) -> np.ndarray:
        """Full flat parameter vector for design values (dict by name, or array in order)."""
        if not isinstance(values, dict):
            values = dict(zip(self.variable_names, np.asarray(values, dtype=float).ravel()))
        p = self.p0.copy()
        for b in self.bound:
            v = float(values.get(b.var.label, b.initial))
            p[list(b.index)] = np.asarray(b.offset) + np.asarray(b.coef) * v
        return p

    def vehicle_at(self, values: dict[str, float] | np.ndarray) -> Vehicle:
        """The validated Vehicle for design values (raises ParameterError if invalid)."""
        return unflatten(self.vehicle, self.parameters(values))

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
        z = ca.MX.sym("z", nz)
        c = self.p0.copy()
        rows_, cols_, vals_ = [], [], []
        for k, b in enumerate(self.bound):
            for i, off, co in zip(b.index, b.offset, b.coef):
                c[i] = off
                rows_.append(i)
                cols_.append(k)
                vals_.append(co)
        S = ca.DM(ca.Sparsity.triplet(len(c), nz, rows_, cols_), vals_)
        v = ca.vertcat(*[b.var.from_scaled(z[k]) for k, b in enumerate(self.bound)])
        p = ca.DM(c) + ca.mtimes(S, v)
        ctx = GraphContext(model, p)
        x_names = list(self.variable_names)
        z0 = np.array([float(b.var.to_scaled(b.initial)) for b in self.bound])
        lbz = np.array([float(b.var.to_scaled(b.var.lower)) for b in self.bound])
        ubz = np.array([float(b.var.to_scaled(b.var.upper)) for b in self.bound])
        p_start = self.parameters(self.initial_values())
        # objective
        t_syms, t0, J, terms = [], [], 0.0, []
        g_expr, lbg, ubg, g_names, blocks = [], [], [], [], []
        for k, (w, m) in enumerate(self.terms):
            base = float(m.numeric(model, self.p0))
            s = abs(base) if base != 0 else 1.0
            term = {"weight": w, "metric": m, "scale": s, "baseline": base}
            if isinstance(m, BandPeak):
                key = f"grid.objective{k}.{m.name}"
                t = ca.MX.sym(f"t{k}")
                f = m.grid_parameter(ctx, key)
                e = m.samples(ctx, f) / s**2 - t**2
                n = m.n_frequencies
                start = sum(int(ca.MX(x).numel()) for x in g_expr)
                g_expr.append(e)
                lbg.append(np.full(n, -np.inf))
                ubg.append(np.zeros(n))
                g_names += [f"{m.name}.epigraph[{i}]" for i in range(n)]
                blocks.append((("epigraph", k), slice(start, start + n)))
                term.update(t_index=nz + len(t_syms), grid_key=key)
                t_syms.append(t)
                t0.append(1.001 * m.numeric(model, p_start) / s)
                x_names.append(f"t[{m.name}]")
                J = J + w * t
            else:
                J = J + w * m.symbolic(ctx) / s
            terms.append(term)
        baselines, aux_syms, aux0, aux_slices = {}, [], [], {}
        n_x = nz + len(t_syms)
        for ci, con in enumerate(self.constraints):
            base = con.baseline(model, self.p0)
            baselines[id(con)] = base
            key = f"grid.constraint{ci}.{con.label}"
            aux = None
            if con.n_aux:
                aux = ca.MX.sym(f"aux{ci}", con.n_aux)
                aux_syms.append(aux)
                aux0.append(con.aux_start(model, p_start))
                aux_slices[id(con)] = slice(n_x, n_x + con.n_aux)
                n_x += con.n_aux
                x_names += con.aux_names()
            e, lo, hi, names = con.rows(ctx, base, key, aux)
            start = sum(int(ca.MX(x).numel()) for x in g_expr)
            g_expr.append(e)
            lbg.append(lo)
            ubg.append(hi)
            g_names += names
            blocks.append((con, slice(start, start + len(names))))
        x = ca.vertcat(z, *t_syms, *aux_syms)
        pkeys = list(ctx.nlp_parameters)
        psyms = [ctx.nlp_parameters[k][0] for k in pkeys]
        pvals = {k: ctx.nlp_parameters[k][1] for k in pkeys}
        offs, param_slices = 0, {}
        for k, sym in zip(pkeys, psyms):
            param_slices[k] = slice(offs, offs + int(sym.numel()))
            offs += int(sym.numel())
        P = ca.vertcat(*psyms) if psyms else ca.MX.sym("p", 0)
        g = ca.vertcat(*g_expr) if g_expr else ca.MX(0, 1)
        fun = ca.Function("nlp", [x, P], [J, g], ["x", "p"], ["f", "g"])
        n_t = len(t_syms)
        fun_scale = (terms[0]["scale"] / terms[0]["weight"]
                     if len(terms) == 1 and terms[0]["weight"] != 0 else 1.0)
        n_aux = n_x - nz - n_t
        aux0_ = np.concatenate(aux0) if aux0 else np.zeros(0)
        return NLP(fun=fun, x0=np.r_[z0, np.array(t0), aux0_],
                   lbx=np.r_[lbz, np.zeros(n_t), np.full(n_aux, -np.inf)],
                   ubx=np.r_[ubz, np.full(n_t, np.inf), np.full(n_aux, np.inf)],
                   lbg=np.concatenate(lbg) if lbg else np.zeros(0),
                   ubg=np.concatenate(ubg) if ubg else np.zeros(0),
                   x_names=x_names, g_names=g_names, blocks=blocks,
                   param_slices=param_slices, param_values=pvals, terms=terms,
                   fun_scale=fun_scale, baselines=baselines, aux_slices=aux_slices)

    # ---------------------------------------------------------------- numeric twin
    def numeric_nlp(self, x: np.ndarray, grids: dict[str, np.ndarray] | None = None
                    ) -> tuple[float, np.ndarray]:
        """(J, g) of the NLP at x through PlanarModel.frequency_response (no MX graph).

        The independent path of the KKT check and of the verification.
        """
        nlp = self.nlp()
        vals = dict(nlp.param_values)
        vals.update(grids or {})
        x = np.asarray(x, dtype=float).ravel()
        nz = len(self.bound)
        p = self.parameters(self.design_values(x[:nz], clip=False))
        model = self.model
        J = 0.0
        g = np.zeros(len(nlp.g_names))
        for term in nlp.terms:
            m, w, s = term["metric"], term["weight"], term["scale"]
            if isinstance(m, BandPeak):
                J += w * x[term["t_index"]]
            else:
                J += w * m.numeric(model, p) / s
        for owner, sl in nlp.blocks:
            if isinstance(owner, tuple):
                term = nlp.terms[owner[1]]
                m, s = term["metric"], term["scale"]
                samples = m.numeric_samples(model, p, vals[term["grid_key"]])
                g[sl] = samples / s**2 - x[term["t_index"]] ** 2
            else:
                key = _grid_key(self, owner)
                aux = x[nlp.aux_slices[id(owner)]] if id(owner) in nlp.aux_slices else None
                g[sl] = owner.numeric_rows(model, p, nlp.baselines[id(owner)],
                                           vals.get(key), aux)
        return float(J), g


def _grid_key(problem: DesignProblem, con: Any) -> str:
    ci = list(problem.constraints).index(con)
    return f"grid.constraint{ci}.{con.label}"
