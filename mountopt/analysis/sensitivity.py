"""AD sensitivities and elasticities of scalar metrics, with a finite-difference check.

A :class:`Metric` builds a scalar CasADi MX expression J(p) of the flat
parameter vector p of a :class:`~mountopt.physics.model.PlanarModel` (every numeric
field of the vehicle, :func:`mountopt.vehicle.params.flatten`) by evaluating the
mapped model Function ``model.frf(n)`` on an MX symbol. Ready metrics:

- :func:`peak_force`: max over a frequency grid of |F_T| per unit excitation;
- :func:`weighted_rms`: ISO 2631-1 weighted RMS acceleration on an ISO 8608 road;
- :func:`response_at`: |X| (or |F_T|) at one frequency.

:func:`elasticities` takes one reverse-mode gradient dJ/dp of the whole
vector and returns the elasticities ∂ln J/∂ln p = (p/J)·dJ/dp, ranked, in a
:class:`SensitivityResult` (table, DataFrame, tornado plot, central
finite-difference check). :func:`frequency_sensitivity` gives the Jacobian
∂ln|H(f)|/∂ln p of a frequency response over a grid, and
:func:`plot_frequency_sensitivity` draws it.

An elasticity is the percentage change of J per percent change of p; it is
unit-free, so stiffnesses [N/m], geometry [m] and fractional orders [-] can be
ranked together. It is undefined for a parameter whose value is 0 (e.g. a
frame attachment at y = 0); there the plain derivative dJ/dp is reported and
the elasticity is NaN.

The drawings live in :mod:`mountopt.plotting` (matplotlib imported lazily there);
:func:`plot_frequency_sensitivity` is re-exported from it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from mountopt.metrics import comfort
from mountopt.metrics import road as road_mod
from mountopt.physics.model import DOFS, PlanarModel
from mountopt.plotting.sensitivity import plot_frequency_sensitivity, plot_tornado
from mountopt.vehicle.params import ParameterError

__all__ = [
    "Metric",
    "SensitivityResult",
    "peak_force",
    "weighted_rms",
    "response_at",
    "elasticities",
    "frequency_sensitivity",
    "plot_frequency_sensitivity",
]

FORCE_TARGETS = ("FT", "FT_x", "FT_y")
"""Names of the transmitted force (norm, x, y) accepted where a DOF name is."""


# --------------------------------------------------------------------------- metrics

@dataclass(frozen=True)
class Metric:
    """A scalar quantity J(p) of the parameter vector, as a CasADi MX expression.

    Parameters
    ----------
    name : str
        Short label used in tables and plots.
    build : callable
        ``build(p) -> casadi.MX``: a 1×1 expression of the MX column ``p``
        (size ``len(model.p0)``, order ``model.parameter_names``).
    unit : str
        Unit of J, for display.
    description : str
        One line saying what J is (grid, excitation, speed).
    """

    name: str
    build: Callable[[ca.MX], ca.MX]
    unit: str = ""
    description: str = ""

    def expression(self, p: ca.MX) -> ca.MX:
        """The scalar expression J(p); raises ParameterError if it is not 1×1."""
        J = self.build(p)
        if not isinstance(J, ca.MX):
            J = ca.MX(J)
        if J.numel() != 1:
            raise ParameterError(f"Metric '{self.name}': build(p) must return a scalar "
                                 f"expression; got shape {J.shape}.")
        return J

    def function(self, model: PlanarModel) -> ca.Function:
        """A CasADi Function ``J(p)`` of the full parameter vector of ``model``."""
        p = ca.MX.sym("p", len(model.p0))
        return ca.Function(_function_name(self.name), [p], [self.expression(p)], ["p"], ["J"])


def _function_name(label: str) -> str:
    """A valid CasADi Function name from a display label."""
    name = re.sub(r"_+", "_", re.sub(r"[^0-9A-Za-z]", "_", label)).strip("_")
    return name if name[:1].isalpha() and name not in ("null", "jac", "hess") else "J"


def _response(model: PlanarModel, p: ca.MX, f: np.ndarray, speed: float,
              excitation: str) -> dict[str, ca.MX]:
    """Outputs of ``model.frf(n)`` (rows × n) at the MX vector p."""
    if not (math.isfinite(float(speed)) and float(speed) > 0):
        raise ParameterError(f"speed must be finite and > 0 m/s; got {speed!r}.")
    u = model.excitation_vector(excitation)
    fn = model.frf(f.size)
    out = fn.call({"p": p, "f": ca.DM(f[None, :]), "V": float(speed), "u": ca.DM(u)})
    return out


def _check_target(target: str) -> str:
    if target not in DOFS and target not in FORCE_TARGETS:
        raise ParameterError(f"response must be a DOF {DOFS} or a transmitted force "
                             f"{FORCE_TARGETS}; got {target!r}.")
    return target


def _magnitude_sq(out: dict[str, ca.MX], target: str) -> ca.MX:
    """|H|² (1×n) of a DOF or of the transmitted force from the frf outputs."""
    if target in DOFS:
        i = DOFS.index(target)
        return out["X_re"][i, :] ** 2 + out["X_im"][i, :] ** 2
    fx = out["FT_re"][0, :] ** 2 + out["FT_im"][0, :] ** 2
    fy = out["FT_re"][1, :] ** 2 + out["FT_im"][1, :] ** 2
    return {"FT": fx + fy, "FT_x": fx, "FT_y": fy}[target]


def _freqs(f_hz: Any) -> np.ndarray:
    f = np.atleast_1d(np.asarray(f_hz, dtype=float)).ravel()
    if f.size == 0 or np.any(~np.isfinite(f) | (f <= 0)):
        raise ParameterError(f"f_hz must hold finite frequencies > 0 Hz; got {f_hz!r}.")
    return f


def _check_band(band: Any) -> tuple[float, float]:
    try:
        lo, hi = (float(b) for b in band)
    except (TypeError, ValueError):
        raise ParameterError(f"band must be a pair (f_lo, f_hi) [Hz]; got {band!r}.") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ParameterError(f"band must satisfy 0 < f_lo < f_hi [Hz]; got {band!r}.")
    return lo, hi


def peak_force(model: PlanarModel, band: tuple[float, float] = (1000.0, 5000.0),
               excitation: str = "powertrain_fy", n_freq: int = 400,
               speed: float = 30.0) -> Metric:
    """Peak transmitted force max_f |F_T(f)| over a linear grid of a band.

    Parameters
    ----------
    model : PlanarModel
        The model whose ``frf(n_freq)`` is evaluated.
    band : (float, float)
        Frequency band [Hz].
    excitation : str
        One of :data:`mountopt.physics.model.EXCITATIONS` (unit input).
    n_freq : int
        Number of linearly spaced grid points in the band (>= 2).
    speed : float
        Forward speed [m/s] (matters only for the road input).

    Returns
    -------
    Metric
        J = max_i |F_T(f_i)| = sqrt(max_i (|F_Tx|² + |F_Ty|²)) [N per unit input].

    Notes
    -----
    The maximum is not smooth where the arg-max jumps between grid points.
    Its derivative here is that of the *active* peak: the gradient of
    ``casadi.mmax`` is the gradient of the sample at the arg-max frequency,
    held fixed. By the envelope theorem this is also the derivative of the
    continuous peak value max_f |F_T(f)| when the peak is resolved by the
    grid (it is not the derivative of the peak frequency). The
    finite-difference check is valid as long as the step does not move the
    arg-max to another grid point.
    """
    lo, hi = _check_band(band)
    if int(n_freq) != n_freq or n_freq < 2:
        raise ParameterError(f"n_freq must be an integer >= 2; got {n_freq!r}.")
    model.excitation_vector(excitation)
    f = np.linspace(lo, hi, int(n_freq))

    def build(p: ca.MX) -> ca.MX:
        return ca.sqrt(ca.mmax(_magnitude_sq(_response(model, p, f, speed, excitation), "FT")))

    return Metric(name="peak_force", build=build, unit="N per unit input",
                  description=f"max |F_T| over {lo:g}-{hi:g} Hz ({int(n_freq)} points), "
                              f"{excitation}, V = {speed:g} m/s")


def weighted_rms(model: PlanarModel, dof_or_point: str | float = 0.0, road: str | float = "C",
                 speed: float = 20.0, band: tuple[float, float] = (0.5, 80.0),
                 n_freq: int = 240, weighting: str | None = "Wk") -> Metric:
    """ISO 2631-1 weighted RMS acceleration on an ISO 8608 road (road input).

    Parameters
    ----------
    model : PlanarModel
        The model.
    dof_or_point : str or float
        A DOF name of :data:`mountopt.physics.model.DOFS` (its acceleration −ω²X), or
        the forward position x_seat [m] of a point of the sprung mass from its
        centre of mass (vertical acceleration −ω²(Y + x_seat·Θ)).
    road : str or float
        ISO 8608 class ``"A"`` ... ``"H"``, ``"good"``/``"average"``, or G_d(n0) [m³].
    speed : float
        Forward speed V [m/s].
    band : (float, float)
        Integration band [Hz] (ISO 2631-1: 0.5 ... 80 Hz).
    n_freq : int
        Log-spaced grid points in the band (>= 16).
    weighting : {"Wk", "Wd"} or None
        ISO 2631-1 weighting (``None``: unweighted RMS).

    Returns
    -------
    Metric
        J = a_w = sqrt(Σ_i w_i |W(f_i)|² |A(f_i)|² G(f_i; V)) [m/s²], the
        quadrature of :func:`mountopt.metrics.comfort.weighted_rms_weights`.
    """
    lo, hi = _check_band(band)
    if int(n_freq) != n_freq or n_freq < 16:
        raise ParameterError(f"n_freq must be an integer >= 16; got {n_freq!r}.")
    road_mod.road_roughness(road)
    if isinstance(dof_or_point, str):
        if dof_or_point not in DOFS:
            raise ParameterError(f"dof_or_point must be a DOF {DOFS} or a seat position x "
                                 f"[m]; got {dof_or_point!r}.")
        rows, where = {DOFS.index(dof_or_point): 1.0}, f"DOF {dof_or_point}"
    else:
        x = float(dof_or_point)
        rows, where = {DOFS.index("y"): 1.0, DOFS.index("theta"): x}, f"seat x = {x:g} m"
    f = np.geomspace(lo, hi, int(n_freq))
    w2 = ca.DM(((2 * np.pi * f) ** 2)[None, :])
    G = road_mod.psd(f, float(speed), road)

    def build(p: ca.MX) -> ca.MX:
        o = _response(model, p, f, speed, "road")
        re = sum((c * o["X_re"][i, :] for i, c in rows.items()), ca.MX.zeros(1, f.size))
        im = sum((c * o["X_im"][i, :] for i, c in rows.items()), ca.MX.zeros(1, f.size))
        return comfort.weighted_rms_from_pair(-w2 * re, -w2 * im, f, G, weighting, (lo, hi))

    return Metric(name="weighted_rms", build=build, unit="m/s^2",
                  description=f"{weighting or 'unweighted'} RMS acceleration, {where}, "
                              f"road {road}, V = {speed:g} m/s, {lo:g}-{hi:g} Hz")


def response_at(model: PlanarModel, dof: str, f_hz: float, excitation: str = "road",
                speed: float = 30.0) -> Metric:
    """Magnitude |X(f)| of a DOF (or |F_T|) at one frequency.

    Parameters
    ----------
    model : PlanarModel
        The model.
    dof : str
        A DOF of :data:`mountopt.physics.model.DOFS`, or ``"FT"``, ``"FT_x"``,
        ``"FT_y"`` for the transmitted force (norm, components).
    f_hz : float
        Frequency [Hz], > 0.
    excitation : str
        One of :data:`mountopt.physics.model.EXCITATIONS`.
    speed : float
        Forward speed [m/s].

    Returns
    -------
    Metric
        J = |X_dof(f)| [m or rad, or N, per unit input].
    """
    target = _check_target(dof)
    f = _freqs(f_hz)
    if f.size != 1:
        raise ParameterError(f"f_hz must be one frequency [Hz]; got {f.size}.")
    model.excitation_vector(excitation)

    def build(p: ca.MX) -> ca.MX:
        return ca.sqrt(_magnitude_sq(_response(model, p, f, speed, excitation), target))

    return Metric(name=f"|{target}|", build=build, unit="per unit input",
                  description=f"|{target}| at {float(f[0]):g} Hz, {excitation}, "
                              f"V = {speed:g} m/s")


# --------------------------------------------------------------------------- elasticities

@dataclass(frozen=True)
class SensitivityResult:
    """Derivatives and elasticities of one metric, ranked by |elasticity|.

    Attributes
    ----------
    metric : str
        Name of the metric.
    description : str
        What the metric is.
    unit : str
        Unit of the metric value.
    value : float
        J at the evaluation point.
    names : tuple of str
        Parameter names, ranked: by |elasticity| descending, then the
        parameters of value 0 by |derivative|.
    values : numpy.ndarray
        Parameter values [SI].
    derivative : numpy.ndarray
        dJ/dp [unit of J per SI unit of p].
    elasticity : numpy.ndarray
        (p/J)·dJ/dp [-]; NaN where p = 0.
    """

    metric: str
    description: str
    unit: str
    value: float
    names: tuple[str, ...]
    values: np.ndarray
    derivative: np.ndarray
    elasticity: np.ndarray
    _function: ca.Function | None = field(default=None, repr=False, compare=False)
    _p: np.ndarray | None = field(default=None, repr=False, compare=False)
    _index: tuple[int, ...] = field(default=(), repr=False, compare=False)

    def __getitem__(self, name: str) -> float:
        """Elasticity of parameter ``name`` (NaN for a parameter of value 0)."""
        return float(self.elasticity[self.names.index(name)])

    def table(self, n: int | None = 15) -> str:
        """Plain-text table of the ``n`` top-ranked parameters (``None``: all).

        Columns: rank, parameter, value [SI], dJ/dp, elasticity.
        """
        k = len(self.names) if n is None else min(int(n), len(self.names))
        width = max([len("parameter")] + [len(s) for s in self.names[:k]])
        head = (f"{self.metric}: {self.description}\n"
                f"J = {self.value:.6g} {self.unit}\n"
                f"{'#':>3}  {'parameter':<{width}}  {'value':>12}  {'dJ/dp':>12}  "
                f"{'elasticity':>11}")
        lines = [head, "-" * (3 + 2 + width + 2 + 12 + 2 + 12 + 2 + 11)]
        for r in range(k):
            e = self.elasticity[r]
            es = "  (p = 0)" if math.isnan(e) else f"{e:+.5f}"
            lines.append(f"{r + 1:>3}  {self.names[r]:<{width}}  {self.values[r]:>12.5g}  "
                         f"{self.derivative[r]:>12.5g}  {es:>11}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()

    def to_frame(self) -> Any:
        """A pandas DataFrame (index: parameter; value, derivative, elasticity), ranked.

        Needs pandas (``pip install pandas``).
        """
        try:
            import pandas as pd
        except ImportError as err:  # pragma: no cover - depends on the environment
            raise ImportError("SensitivityResult.to_frame needs pandas: pip install pandas") \
                from err
        return pd.DataFrame({"value": self.values, "derivative": self.derivative,
                             "elasticity": self.elasticity},
                            index=pd.Index(list(self.names), name="parameter"))

    def plot(self, ax: Any = None, n: int = 12) -> Any:
        """Tornado chart of the ``n`` largest |elasticities| (parameters of value 0 omitted).

        Returns the matplotlib Axes; see :func:`mountopt.plotting.sensitivity.plot_tornado`.
        """
        return plot_tornado(self.names, self.elasticity, ax=ax, n=n,
                            title=f"{self.metric} = {self.value:.4g} {self.unit}")

    def fd_derivatives(self, rel_step: float = 1e-6, n: int | None = None) -> np.ndarray:
        """Central finite-difference dJ/dp of the ``n`` top-ranked entries (``None``: all).

        The step is h = rel_step·|p| (rel_step in SI units where p = 0).
        """
        if self._function is None or self._p is None:
            raise RuntimeError("SensitivityResult has no metric function to re-evaluate; "
                               "build it with sensitivity.elasticities().")
        if not (math.isfinite(rel_step) and rel_step > 0):
            raise ParameterError(f"rel_step must be finite and > 0; got {rel_step!r}.")
        k = len(self.names) if n is None else min(int(n), len(self.names))
        out = np.empty(k)
        for r in range(k):
            i = self._index[r]
            h = rel_step * (abs(self._p[i]) if self._p[i] != 0 else 1.0)
            pp, pm = self._p.copy(), self._p.copy()
            pp[i] += h
            pm[i] -= h
            out[r] = (float(self._function(pp)) - float(self._function(pm))) / (2 * h)
        return out

    def check_fd(self, rel_step: float = 1e-6, n: int | None = None,
                 atol: float = 1e-5) -> float:
        """Max relative discrepancy between the AD derivatives and central differences.

        Parameters
        ----------
        rel_step : float
            Relative step h/|p| (absolute step [SI] where p = 0).
        n : int or None
            Check the ``n`` top-ranked entries (``None``: all of them).
        atol : float
            Floor of the denominator, in elasticity units: entries whose
            elasticity is below ``atol`` are compared absolutely, since their
            finite differences are mostly round-off.

        Returns
        -------
        float
            max_i |s_fd − s_ad| / max(|s_ad|, atol), with s = dJ/dp·|p|/J the
            elasticity (s = dJ/dp/J, per SI unit, where p = 0).
        """
        fd = self.fd_derivatives(rel_step, n)
        k = fd.size
        scale = np.where(self.values[:k] != 0, np.abs(self.values[:k]), 1.0) / abs(self.value)
        s_ad, s_fd = self.derivative[:k] * scale, fd * scale
        return float(np.max(np.abs(s_fd - s_ad) / np.maximum(np.abs(s_ad), atol)))


def _as_metric(metric: Metric | Callable[[ca.MX], ca.MX]) -> Metric:
    if isinstance(metric, Metric):
        return metric
    if callable(metric):
        return Metric(name=getattr(metric, "__name__", "J"), build=metric)
    raise ParameterError(f"metric must be a Metric or a callable p -> MX; got {metric!r}.")


def _selection(model: PlanarModel, params: Sequence[str] | None) -> list[int]:
    names = list(model.parameter_names)
    if params is None:
        return list(range(len(names)))
    if isinstance(params, str):
        params = [params]
    idx = {n: i for i, n in enumerate(names)}
    unknown = [n for n in params if n not in idx]
    if unknown:
        raise KeyError(f"unknown parameters {unknown}; see PlanarModel.parameter_names")
    return [idx[n] for n in params]


def elasticities(model: PlanarModel, metric: Metric | Callable[[ca.MX], ca.MX],
                 params: Sequence[str] | None = None, p: Any = None) -> SensitivityResult:
    """Derivatives dJ/dp and elasticities ∂ln J/∂ln p by one reverse-mode gradient.

    Parameters
    ----------
    model : PlanarModel
        The model (parameter names and default values ``p0``).
    metric : Metric or callable
        The scalar J(p); a plain callable ``p -> casadi.MX`` is accepted.
    params : sequence of str, optional
        Parameter names to report (default: every entry of the vector).
    p : dict, array or Vehicle, optional
        Evaluation point (see :meth:`PlanarModel.parameters`); default ``p0``.

    Returns
    -------
    SensitivityResult
        Ranked by |elasticity|; parameters of value 0 get the plain derivative
        and a NaN elasticity, and are ranked last by |derivative|.

    Raises
    ------
    ParameterError
        If J is 0 or not finite at the point (elasticities undefined).
    """
    metric = _as_metric(metric)
    psym = ca.MX.sym("p", len(model.p0))
    J = metric.expression(psym)
    fun = ca.Function(_function_name(metric.name), [psym], [J], ["p"], ["J"])
    grad = ca.Function("grad", [psym], [J, ca.gradient(J, psym)], ["p"], ["J", "dJ"])
    pv = model.parameters(p)
    Jv, g = grad(pv)
    Jv, g = float(Jv), np.asarray(g, dtype=float).ravel()
    if not math.isfinite(Jv) or Jv == 0.0:
        raise ParameterError(f"Metric '{metric.name}' is {Jv!r} at this point: its "
                             "elasticities are undefined.")
    sel = _selection(model, params)
    vals, der = pv[sel], g[sel]
    with np.errstate(invalid="ignore", divide="ignore"):
        el = np.where(vals != 0, vals * der / Jv, np.nan)
    key = [(0, -abs(e), i) if not math.isnan(e) else (1, -abs(d), i)
           for i, (e, d) in enumerate(zip(el, der))]
    order = [k[2] for k in sorted(key)]
    names = tuple(model.parameter_names[sel[i]] for i in order)
    return SensitivityResult(metric=metric.name, description=metric.description,
                             unit=metric.unit, value=Jv, names=names, values=vals[order],
                             derivative=der[order], elasticity=el[order], _function=fun,
                             _p=pv, _index=tuple(sel[i] for i in order))


# --------------------------------------------------------------------------- over frequency

def frequency_sensitivity(model: PlanarModel, dof_or_force: str,
                          params: Sequence[str] | None, f_hz: Any,
                          excitation: str = "road", speed: float = 30.0,
                          p: Any = None) -> np.ndarray:
    """Elasticities ∂ln|H(f)|/∂ln p of a frequency response over a grid.

    Parameters
    ----------
    model : PlanarModel
        The model.
    dof_or_force : str
        A DOF of :data:`mountopt.physics.model.DOFS`, or ``"FT"``, ``"FT_x"``,
        ``"FT_y"`` (transmitted force: norm, components).
    params : sequence of str or None
        Parameter names (columns), ``None`` for all.
    f_hz : array_like
        Frequencies [Hz], > 0.
    excitation : str
        One of :data:`mountopt.physics.model.EXCITATIONS`.
    speed : float
        Forward speed [m/s].
    p : dict, array or Vehicle, optional
        Evaluation point; default ``p0``.

    Returns
    -------
    numpy.ndarray
        Shape (n_f, n_params): p_j ∂ln|H(f_i)|/∂p_j, the CasADi Jacobian of
        ln|H| = ½ ln(re² + im²) with respect to the selected entries. Columns
        of parameters whose value is 0 are 0 (p ∂/∂p vanishes). Rows where
        |H| = 0 are not finite.
    """
    target = _check_target(dof_or_force)
    f = _freqs(f_hz)
    model.excitation_vector(excitation)
    sel = _selection(model, params)
    pv = model.parameters(p)
    q = ca.MX.sym("q", len(sel))
    E = ca.DM.zeros(len(pv), len(sel))
    base = pv.copy()
    for j, i in enumerate(sel):
        E[i, j] = 1.0
        base[i] = 0.0
    pexpr = ca.DM(base) + ca.mtimes(E, q)
    logH = 0.5 * ca.log(_magnitude_sq(_response(model, pexpr, f, speed, excitation), target))
    jac = ca.Function("dlogH", [q], [ca.jacobian(ca.vec(logH), q)])
    Jm = np.asarray(jac(pv[sel]), dtype=float).reshape(f.size, len(sel))
    return Jm * pv[sel][None, :]

