"""Model updating: assumed parameters identified from measured FRFs (MODEL.md section 15).

:func:`update_model` poses the least-squares fit of the model's FRFs to
measured ones (:class:`~mountopt.metrics.frf_misfit.FRFMisfit`: log-magnitude
and phase, frequency- and coherence-weighted) as a
:class:`~mountopt.design.problem.DesignProblem` whose design variables are the
chosen assumed parameters, solves it with :func:`~mountopt.design.solve.solve`
(IPOPT on the model's own graph), and reports, as the DMA and mount fits do,

- the identified values and their standard errors, cov = s²·(JᵀJ)⁻¹,
  s² = RSS/(n − p), J the Jacobian of the weighted residuals with respect to
  the parameters (in their SI units) at the optimum;
- the correlation matrix;
- a verdict per parameter: ``"identified"``; ``"not seen by the data"`` (its
  column of J, scaled by the value, is below 1e-6 of the largest: the measured
  outputs do not depend on it, and it is left at its start value, reported
  rather than silently fixed); ``"not separable from <q>"`` (|correlation| >
  0.999); ``"poorly determined"`` (standard error above half the value).

The standard errors assume independent residuals of equal variance after
weighting; with a coherence weight they are those of the weighted problem.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
import pandas as pd

from mountopt.design.problem import DesignProblem
from mountopt.design.solve import solve
from mountopt.design.variables import DesignVariable
from mountopt.errors import DesignError, FitError, ParameterError
from mountopt.metrics.base import DESIGN_SPEED, GraphContext
from mountopt.metrics.frf_misfit import FRFMisfit
from mountopt.physics.measured_frf import MeasuredFRF, read_frf
from mountopt.physics.model import PlanarModel
from mountopt.vehicle.parameter_vector import match_paths
from mountopt.vehicle.validation import check_parameter

__all__ = ["ModelUpdate", "update_model", "UNSEEN", "IDENTIFIED"]

IDENTIFIED = "identified"
UNSEEN = "not seen by the data"
_UNSEEN_RTOL = 1e-6
_CORR_MAX = 0.999
_REL_SE_MAX = 0.5


@dataclass(frozen=True, kw_only=True)
class ModelUpdate:
    """The result of :func:`update_model`.

    Attributes
    ----------
    values, initial : dict of str to float
        Identified and start values of each parameter [SI].
    std_errors : dict of str to float
        Standard errors [SI] (inf for a parameter the data do not see).
    correlation : pandas.DataFrame
        Correlations of the parameters the data see.
    verdict : dict of str to str
        Per parameter (module notes).
    misfit_before, misfit_after : dict of str to float
        RMS misfit per measured channel at the start and at the optimum.
    vehicle : Vehicle
        The updated vehicle.
    result : OptimizationResult
        The solve's own result (status, iterations, times).
    s : float
        Residual standard deviation sqrt(RSS/(n − p)).
    """

    values: dict[str, float]
    initial: dict[str, float]
    std_errors: dict[str, float]
    correlation: pd.DataFrame
    verdict: dict[str, str]
    misfit_before: dict[str, float]
    misfit_after: dict[str, float]
    vehicle: Any
    result: Any
    s: float
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return bool(self.result.success)

    @property
    def identifiable(self) -> dict[str, bool]:
        """Whether each parameter is identified by the data."""
        return {k: v == IDENTIFIED for k, v in self.verdict.items()}

    def table(self, truth: Mapping[str, float] | None = None) -> pd.DataFrame:
        """Parameter, start, value, standard error, relative error, verdict (and the true
        value and the error in standard errors when ``truth`` is given)."""
        rows = []
        for k, v in self.values.items():
            se = self.std_errors[k]
            row = dict(parameter=k, initial=self.initial[k], value=v, std_error=se,
                       rel_error=se / abs(v) if v else math.nan, verdict=self.verdict[k])
            if truth is not None and k in truth:
                row["true"] = float(truth[k])
                row["error_in_se"] = ((v - truth[k]) / se if 0 < se < math.inf else math.nan)
            rows.append(row)
        return pd.DataFrame(rows).set_index("parameter")


def _variables(problem_names: list[str], p0: np.ndarray, parameters: Sequence[str],
               bounds: Mapping[str, Any] | None) -> list[DesignVariable]:
    if isinstance(parameters, str) or not parameters:
        raise ParameterError(f"update_model: parameters must be a non-empty sequence of "
                             f"parameter names; got {parameters!r}.")
    bounds = dict(bounds or {})
    unknown = set(bounds) - set(parameters)
    if unknown:
        raise ParameterError(f"update_model: bounds name {sorted(unknown)}, which are not "
                             f"among the parameters {list(parameters)}.")
    out = []
    for name in parameters:
        hits = match_paths(str(name), problem_names)
        if not hits:
            raise ParameterError(f"update_model: {name!r} matches no parameter of the vehicle "
                                 "(names of mountopt.vehicle.parameter_names(vehicle); '*' "
                                 "matches one segment).")
        v0 = float(p0[problem_names.index(hits[0])])
        if name in bounds:
            try:
                lo, hi = (float(b) for b in bounds[name])
            except (TypeError, ValueError):
                raise ParameterError(f"update_model: bounds[{name!r}] must be (lower, upper) "
                                     f"[SI]; got {bounds[name]!r}.") from None
        else:
            if not v0 > 0:
                raise ParameterError(f"update_model: {name!r} is {v0:g} at the start; give "
                                     "its bounds= (the default is the start value / 4 to × 4).")
            lo, hi = v0 / 4.0, v0 * 4.0
        for b in (lo, hi):
            check_parameter(hits[0], b, f"update_model: bounds of {name!r}")
        scale = "log" if lo > 0 else "linear"
        try:
            out.append(DesignVariable(str(name), lo, hi, initial=min(max(v0, lo), hi),
                                      scale=scale, ties=tuple(hits[1:]), tie="equal",
                                      name=str(name)))
        except DesignError as err:
            raise ParameterError(f"update_model: {err}") from None
    return out


def _jacobian(problem: DesignProblem, metric: FRFMisfit, values: dict[str, float]
              ) -> tuple[np.ndarray, np.ndarray]:
    """(weighted residuals, their Jacobian in the variables' SI values) at ``values``."""
    v = ca.MX.sym("v", len(problem.bound))
    p0 = problem.parameters(values)
    entries = [ca.MX(float(x)) for x in p0]
    for k, b in enumerate(problem.bound):
        for i, o, c in zip(b.index, b.offset, b.coef):
            entries[i] = o + c * v[k]
    ctx = GraphContext(problem.model, ca.vertcat(*entries))
    r = metric.residuals(ctx)
    q, q0 = ctx.parameter_column()
    fun = ca.Function("residual_jacobian", [v, q], [r, ca.jacobian(r, v)])
    x = np.array([values[b.var.label] for b in problem.bound])
    rv, J = fun(x, q0)
    return np.asarray(rv).ravel(), np.asarray(J)


def update_model(model: PlanarModel, measured: Any, parameters: Sequence[str],
                 bounds: Mapping[str, Any] | None = None, *, speed: float = DESIGN_SPEED,
                 weight: str = "coherence", jit: bool = False,
                 options: Mapping[str, Any] | None = None, quiet: bool = True) -> ModelUpdate:
    """Identify assumed parameters of ``model`` from measured FRFs by least squares.

    Parameters
    ----------
    model : PlanarModel
        The model to update: its vehicle is the start, its mount
        representations those of the fit.
    measured : MeasuredFRF or path
        Measured channels (:func:`mountopt.io.read_frf`), each an output of the
        model (DOF, mount end, mount force, F_T) per unit of one excitation.
    parameters : sequence of str
        Flat parameter names to identify (``*`` wildcards tie every match to
        one value, e.g. ``"mounts.*.material.E0"``).
    bounds : dict, optional
        ``{name: (lower, upper)}`` [SI]; default the start value / 4 to × 4.
    speed : float
        Forward speed V [m/s] (a road excitation's wheelbase delay).
    weight : {"coherence", "none"}
        Coherence weighting of the residuals, where the data give one.
    jit : bool
        Compile the NLP (:func:`mountopt.design.solve.solve`).
    options : dict, optional
        IPOPT options over the defaults (here the exact Hessian, ``tol`` 1e-10).
    quiet : bool
        Suppress IPOPT's log.

    Returns
    -------
    ModelUpdate
    """
    if not isinstance(model, PlanarModel):
        raise ParameterError(f"update_model: model must be a PlanarModel; got "
                             f"{type(model).__name__}.")
    if not isinstance(measured, MeasuredFRF):
        if isinstance(measured, str) or hasattr(measured, "__fspath__"):
            measured = read_frf(measured)
        else:
            raise ParameterError(f"update_model: measured must be a MeasuredFRF or a file; got "
                                 f"{type(measured).__name__}.")
    for flag, value in (("jit", jit), ("quiet", quiet)):
        if not isinstance(value, bool):
            raise ParameterError(f"update_model: {flag} must be True or False; got {value!r}.")
    if options is not None and not isinstance(options, Mapping):
        raise ParameterError(f"update_model: options must be a mapping of IPOPT options; got "
                             f"{type(options).__name__}.")
    metric = FRFMisfit(measured, speed=speed, weight=weight)
    names, p0 = list(model.parameter_names), model.p0
    variables = _variables(names, p0, parameters, bounds)
    mm = {n: rep for n, (rep, _) in model.mounts.items()}
    ne = {n: N for n, (_, N) in model.mounts.items()}
    problem = DesignProblem(vehicle=model.vehicle, variables=variables, objective=metric,
                            mount_model=mm, n_elements=ne, name="model_update")
    n, p = metric.n_residuals, len(variables)
    if n <= p:
        raise ParameterError(f"update_model: {n} residuals for {p} parameters; give more "
                             "frequencies or channels.")
    # the exact Hessian: five or so parameters, and Newton's method converges where the
    # limited-memory one crawls on a least-squares valley (500 iterations, not 15)
    opts = {"tol": 1e-10, "acceptable_tol": 1e-8, "max_iter": 200,
            "hessian_approximation": "exact"}
    opts.update(dict(options or {}))
    res = solve(problem, options=opts, quiet=quiet, jit=jit, refine=False)
    values = {k: float(v) for k, v in res.x.items()}
    initial = problem.initial_values()
    if not res.x:
        raise FitError(f"update_model: no optimum: {res.message}")
    rv, J = _jacobian(problem, metric, values)
    labels = problem.variable_names
    scaled = np.linalg.norm(J * np.array([abs(values[k]) or 1.0 for k in labels]), axis=0)
    seen = scaled > _UNSEEN_RTOL * max(float(np.max(scaled)), 1e-300)
    s2 = float(rv @ rv) / max(n - int(seen.sum()), 1)
    Js = J[:, seen]
    se = np.full(p, np.inf)
    corr = np.full((int(seen.sum()),) * 2, np.nan)
    if seen.any():
        try:
            cov = s2 * np.linalg.inv(Js.T @ Js)
            se[seen] = np.sqrt(np.abs(np.diag(cov)))
            with np.errstate(invalid="ignore", divide="ignore"):
                corr = cov / np.outer(se[seen], se[seen])
        except np.linalg.LinAlgError:
            pass
    seen_labels = [k for k, s in zip(labels, seen) if s]
    verdict = {}
    for k, lab in enumerate(labels):
        if not seen[k]:
            verdict[lab] = UNSEEN
            continue
        j = seen_labels.index(lab)
        partners = [seen_labels[i] for i in range(len(seen_labels))
                    if i != j and abs(corr[j, i]) > _CORR_MAX]
        if partners:
            verdict[lab] = f"not separable from {', '.join(partners)}"
        elif not se[k] <= _REL_SE_MAX * abs(values[lab]):
            verdict[lab] = "poorly determined"
        else:
            verdict[lab] = IDENTIFIED
    pm = problem.model
    return ModelUpdate(values=values, initial=initial,
                       std_errors=dict(zip(labels, se.tolist())),
                       correlation=pd.DataFrame(corr, index=seen_labels, columns=seen_labels),
                       verdict=verdict,
                       misfit_before=metric.per_channel(pm, problem.parameters(initial)),
                       misfit_after=metric.per_channel(pm, problem.parameters(values)),
                       vehicle=res.vehicle, result=res, s=math.sqrt(s2),
                       extra={"problem": problem, "metric": metric, "jacobian": J})
