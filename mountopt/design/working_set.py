"""The epigraph of a band-peak objective on a working set of its grid points.

``hf_force``'s epigraph has a row |F(f_i)|²/s² <= t² at each of 500 frequencies,
and at its optimum two of them are active (the band edge and one resonance).
Each row costs IPOPT a Jacobian row and a row of its linear system. A
:class:`~mountopt.metrics.force.PeakForce` objective with ``working_rows = M``
enters the NLP the solver runs (``build_nlp(problem, working=True)``) with M
rows only, on a grid parameter of M points that :class:`WorkingSet` picks from
the whole grid:

1. at the start design: the band edges, the local maxima of |F|² with their
   neighbours (at most M/2 points), the rest spread evenly over the grid
   (:func:`initial_rows`);
2. after IPOPT converged on them: every point of the whole grid is evaluated
   at the optimum; the points outside the set above t²(1 + :data:`GROW_RTOL`)
   enter it, each local maximum of |F|² among them with its two neighbours, in
   place of the rows farthest below t² (:func:`grown_rows`), and IPOPT
   re-solves from the optimum with its multipliers (a warm start);
3. when no point is above: the optimum of the working NLP is a point of the
   whole NLP at which every row holds (to :data:`GROW_RTOL` of t²) and whose
   multipliers are those of the working rows and zero elsewhere, so it is a
   KKT point of the whole NLP (:func:`~mountopt.design.kkt.kkt_check` checks
   it there), and its t is the grid peak to 5e-7.

A band-peak constraint ``Constraint(PeakForce(working_rows=M), upper=...)`` (rows
|F(f_i)|²/s² <= b at every grid point, b its bound) takes a working set the same way,
with b in place of t²: the points near or above b are rows (at the start the band
edges and peaks), the points outside above b(1 + :data:`GROW_RTOL`) at the optimum
enter and IPOPT re-solves warm; at the end every point of the whole grid holds.

The solution is then lifted onto the whole NLP (:meth:`WorkingSet.lift`: every row's
value, the multipliers scattered, zero off the set), so that the report, the peak
checks, the KKT check and a warm start see the NLP of the problem as without a
working set; only IPOPT ran on fewer rows. The grid refinement of
:func:`~mountopt.design.solve.solve` (grid points moved onto missed peaks) works on
the whole grid; the moved points enter the working set.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mountopt.design.constraints import Constraint
from mountopt.design.limits import parameter_index
from mountopt.design.nlp import NLP, build_nlp
from mountopt.design.nlp_instance import NLPInstance, grid_key
from mountopt.design.problem import DesignProblem
from mountopt.metrics.base import local_maxima

__all__ = ["GROW_RTOL", "MAX_ROUNDS", "WorkingSet", "initial_rows", "grown_rows"]

GROW_RTOL = 1e-6
"""A grid point outside the working set holds when its row is at most t²·GROW_RTOL above
zero (|F|/s at most t(1 + GROW_RTOL/2))."""

MAX_ROUNDS = 8
"""Working-set rounds of one solve at most (then the solve fails, saying so)."""


def _fill(chosen: list[int], n: int, m: int) -> np.ndarray:
    """``chosen`` (indices into a grid of n points, in order of priority, at most m of them
    kept) completed to m distinct indices spread evenly over the grid, sorted."""
    out: list[int] = []
    seen: set[int] = set()
    for i in chosen:
        if len(out) < m and 0 <= i < n and i not in seen:
            out.append(int(i))
            seen.add(int(i))
    # then m targets spread evenly over the grid: each one without a chosen point within
    # half a spacing takes the free point nearest to it; the rest the free points
    # farthest from every chosen one
    # (more such targets than places left: an evenly spread choice of them)
    half = 0.5 * (n - 1) / max(m - 1, 1)
    targets = [c for c in np.linspace(0, n - 1, m)
               if np.min(np.abs(np.array(out) - c), initial=np.inf) > half]
    room = m - len(out)
    if room > 0 and len(targets) > room:
        targets = [targets[int(i)] for i in np.round(np.linspace(0, len(targets) - 1, room))]
    for c in targets[:max(room, 0)]:
        free = np.setdiff1d(np.arange(n), out)
        out.append(int(free[np.argmin(np.abs(free - c))]))
    while len(out) < min(m, n):
        free = np.setdiff1d(np.arange(n), out)
        gap = np.min(np.abs(free[:, None] - np.array(out)[None, :]), axis=1)
        out.append(int(free[np.argmax(gap)]))
    return np.sort(np.array(out, dtype=int))


def _peaks(s: np.ndarray, among: np.ndarray | None = None) -> list[int]:
    """The local maxima of ``s`` (restricted to the indices ``among``) with their
    neighbours, highest first."""
    top = local_maxima(s)
    if among is not None:
        top = np.intersect1d(top, among)
    out: list[int] = []
    for i in top[np.argsort(-s[top], kind="stable")]:
        out += [j for j in (int(i), int(i) - 1, int(i) + 1) if 0 <= j < s.size and j not in out]
    return out


def initial_rows(s: np.ndarray, m: int) -> np.ndarray:
    """The m grid points a working set starts with, for the rows ``s`` on the whole grid:
    the band edges, the local maxima with their neighbours, highest first (at most m/2
    points), the rest spread evenly (sorted indices)."""
    n = int(s.size)
    near = _peaks(s)[: m // 2]
    return _fill([0, n - 1, *near], n, m)


def grown_rows(s: np.ndarray, t2: float, rows: np.ndarray, m: int,
               rtol: float = GROW_RTOL) -> np.ndarray | None:
    """The working set after an optimum at which the whole grid's rows are ``s`` (|F|²/s²)
    and the epigraph variable is t (``t2`` = t²), or None when every point outside
    ``rows`` holds (``s <= t2·(1 + rtol)``).

    The points above enter (each local maximum of s among them with its neighbours,
    highest first), in place of the rows with the lowest s."""
    outside = np.setdiff1d(np.arange(s.size), rows)
    above = outside[s[outside] > t2 * (1.0 + rtol)]
    if not above.size:
        return None
    add = _peaks(s, above) or [int(i) for i in above[np.argsort(-s[above])]]
    keep = [int(i) for i in rows[np.argsort(-s[rows], kind="stable")]]
    return _fill([*add, *keep], int(s.size), m)


@dataclass
class WorkingSet:
    """The working rows of a plain problem's band-peak epigraphs and the maps between its
    working NLP (:attr:`work`) and its NLP (:attr:`full`).

    Attributes
    ----------
    rows : dict
        By grid key, the indices into the whole grid of the points that are rows.
    rounds : int
        Working-set rounds so far (re-solves after points entered).
    """

    problem: DesignProblem
    inst: NLPInstance
    full: NLP
    work: NLP
    rows: dict[str, np.ndarray] = field(default_factory=dict)
    rounds: int = 0
    clip: bool = True             # the design of x clipped to the bounds (a scenario: not)
    last: tuple[bytes, dict[str, tuple[np.ndarray, float]]] | None = field(
        default=None, repr=False)     # the last samples, by x and grids

    @classmethod
    def of(cls, problem: DesignProblem, inst: NLPInstance, clip: bool = True
           ) -> WorkingSet | None:
        """The working set of ``problem`` with the numbers ``inst`` (None if no objective
        takes one)."""
        work = build_nlp(problem, working=True)
        if not work.working:
            return None
        return cls(problem=problem, inst=inst, full=build_nlp(problem), work=work, clip=clip)

    # ------------------------------------------------------------------ numbers
    def samples(self, x: np.ndarray, grids: Mapping[str, np.ndarray]
                ) -> dict[str, tuple[np.ndarray, float]]:
        """By grid key, the rows |F(f_i)|²/s² on the whole grid at the design of x and t²."""
        problem, inst = self.problem, self.inst
        nz = len(problem.bound)
        memo = b"".join([np.asarray(x, dtype=float).tobytes(),
                         *(np.asarray(grids[k], dtype=float).tobytes()
                           for k in sorted(self.work.working))])
        if self.last is not None and self.last[0] == memo:     # the last grow's, at lift
            return self.last[1]
        p = problem.parameters(problem.design_values(x[:nz], clip=self.clip), inst.p0)
        out = {}
        for k, term in enumerate(self.full.terms):
            key = term.get("grid_key")
            if key in self.work.working:
                s = inst.metrics[k].numeric_samples(problem.model, p, grids[key])
                out[key] = (np.asarray(s, dtype=float) / inst.term_scales[k] ** 2,
                            float(x[term["t_index"]]) ** 2)
        for owner, sl in self.full.blocks:      # band-peak constraints: rows and bound
            key = self._key(self.full, owner)
            if key in self.work.working and not isinstance(owner, tuple):
                ci = parameter_index(problem.constraints, owner)
                s = inst.constraints[ci].numeric_rows(problem.model, p, inst.baselines[ci],
                                                      grids[key])
                out[key] = (np.asarray(s, dtype=float), float(inst.ubg[sl][0]))
        self.last = (memo, out)
        return out

    def choose(self, x: np.ndarray, grids: Mapping[str, np.ndarray],
               lam_g: np.ndarray | None = None) -> None:
        """Pick the rows at x (:func:`initial_rows`; with ``lam_g`` of the whole NLP, the
        rows with a multiplier first)."""
        for key, (s, _t2) in self.samples(x, grids).items():
            lam = (None if lam_g is None
                   else np.asarray(lam_g, dtype=float)[self.block(self.full, key)])
            parts = []
            for a, b, m in self.stretches(key):
                rows = initial_rows(s[a:b], m)
                if lam is not None:
                    la = lam[a:b]
                    act = [int(i) for i in np.flatnonzero(la != 0)[np.argsort(-la[la != 0])]]
                    rows = _fill([*act, *rows], b - a, m)
                parts.append(a + rows)
            self.rows[key] = np.concatenate(parts)

    def grow(self, x: np.ndarray, grids: Mapping[str, np.ndarray], lam_g: np.ndarray
             ) -> np.ndarray | None:
        """After an optimum x (multipliers ``lam_g`` of the working NLP): the points above
        t² enter; returns the multipliers of the new working rows (those of the rows kept,
        zero for the new ones), or None when every point holds."""
        old = self.row_map()
        if not self.update(x, grids):
            return None
        return self._carry(np.asarray(lam_g, dtype=float), old)

    def update(self, x: np.ndarray, grids: Mapping[str, np.ndarray]) -> bool:
        """The points above t² at x enter (:func:`grown_rows`); whether any did."""
        changed = False
        for key, (s, t2) in self.samples(x, grids).items():
            parts, grew = [], False
            for a, b, m in self.stretches(key):
                rows = self.rows[key]
                mine = rows[(rows >= a) & (rows < b)] - a
                new = grown_rows(s[a:b], t2, mine, m)
                grew |= new is not None
                parts.append(a + (mine if new is None else new))
            if grew:
                self.rows[key] = np.concatenate(parts)
                changed = True
        self.rounds += changed
        return changed

    def moved(self, x: np.ndarray, grids: Mapping[str, np.ndarray],
              before: Mapping[str, np.ndarray], lam_g: np.ndarray) -> np.ndarray:
        """After the refinement moved points of the whole grids (``before``: the grids
        as they were): the moved points enter each working set as its first rows, the
        rows kept follow by their value at x; returns the multipliers carried over."""
        old = self.row_map()
        self.follow(x, grids, before)
        return self._carry(np.asarray(lam_g, dtype=float), old, before, grids)

    def follow(self, x: np.ndarray, grids: Mapping[str, np.ndarray],
               before: Mapping[str, np.ndarray]) -> None:
        """The rows after the whole grids moved from ``before``: the moved points first,
        then the rows kept, highest at x first."""
        for key, (s, _t2) in self.samples(x, grids).items():
            g = np.asarray(grids[key])
            moved = ~np.isin(g, before[key])
            was = np.isin(g, np.asarray(before[key])[self.rows[key]])
            parts = []
            for a, b, m in self.stretches(key):
                new = [int(i) for i in np.flatnonzero(moved[a:b])]
                kept = np.flatnonzero(was[a:b])
                parts.append(a + _fill([*new, *kept[np.argsort(-s[a:b][kept])]], b - a, m))
            self.rows[key] = np.concatenate(parts)

    # ------------------------------------------------------------------ maps
    def _constraint(self, key: str) -> bool:
        """Whether the working rows on the grid ``key`` are a constraint's (their bound
        is ubg; an epigraph's rows are |F|²/s² - t² <= 0)."""
        return not any(t.get("grid_key") == key for t in self.full.terms)

    def stretches(self, key: str) -> list[tuple[int, int, int]]:
        """The stretches of the whole grid ``key`` whose rows a working set picks apart
        (an :class:`~mountopt.metrics.order_force.OrderForce`'s segments:
        :attr:`~mountopt.metrics.base.SampledPeak.stretchwise`): (start, stop, working
        rows) of each; one stretch, the whole grid, for a pointwise band peak."""
        n = self.work.working[key]                  # the whole grid's points
        for term in self.full.terms:
            m = term.get("metric")
            if term.get("grid_key") == key and not m.pointwise:
                model = self.problem.model
                whole = m.working_counts(model, n)
                ends = np.cumsum(np.r_[0, whole])
                return [(int(a), int(b), int(c)) for a, b, c in
                        zip(ends[:-1], ends[1:], m.working_counts(model, self._size(key)))]
        return [(0, n, self._size(key))]

    def _size(self, key: str) -> int:
        sl = self.block(self.work, key)
        return sl.stop - sl.start

    def _key(self, nlp: NLP, owner: Any) -> str | None:
        """The grid key of the block of ``owner`` (an epigraph or a band-peak constraint;
        None for another block)."""
        if isinstance(owner, tuple):
            return nlp.terms[owner[1]].get("grid_key")
        if isinstance(owner, Constraint):
            return grid_key(self.problem, parameter_index(self.problem.constraints, owner))
        return None

    def block(self, nlp: NLP, key: str) -> slice:
        """The rows of ``nlp`` of the epigraph (or band-peak constraint) on the grid
        ``key``."""
        for owner, sl in nlp.blocks:
            if self._key(nlp, owner) == key:
                return sl
        raise KeyError(key)

    def row_map(self) -> np.ndarray:
        """The row of the whole NLP of every row of the working NLP."""
        parts = []
        for (owner, _ws), (_o, fs) in zip(self.work.blocks, self.full.blocks):
            key = self._key(self.work, owner)
            if key in self.work.working:
                parts.append(fs.start + self.rows[key])
            else:
                parts.append(np.arange(fs.start, fs.stop))
        return np.concatenate(parts).astype(int) if parts else np.zeros(0, dtype=int)

    def _carry(self, lam: np.ndarray, old: np.ndarray,
               before: Mapping[str, np.ndarray] | None = None,
               grids: Mapping[str, np.ndarray] | None = None) -> np.ndarray:
        """Multipliers of the working rows now, from ``lam`` on the rows ``old`` (rows of
        the whole NLP); on grids moved from ``before`` an epigraph row's multiplier goes
        with its frequency (a moved point starts at zero)."""
        full = np.zeros(len(self.full.g_names))
        full[old] = lam
        if before is not None and grids is not None:
            for key in self.rows:
                sl = self.block(self.full, key)
                src = full[sl]
                f_old, f_new = np.asarray(before[key]), np.asarray(grids[key])
                on = np.flatnonzero(src)
                pos = np.minimum(np.searchsorted(f_new, f_old[on]), f_new.size - 1)
                hit = f_new[pos] == f_old[on]
                block = np.zeros(sl.stop - sl.start)
                block[pos[hit]] = src[on][hit]
                full[sl] = block
        return full[self.row_map()]

    def grids(self, grids: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The working NLP's grid parameters: each working grid's points at its rows."""
        out = dict(grids)
        for key, r in self.rows.items():
            out[key] = np.asarray(grids[key], dtype=float)[r]
        return out

    def bounds(self, lbg: np.ndarray, ubg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The working NLP's row bounds from those of the whole NLP."""
        rm = self.row_map()
        return lbg[rm], ubg[rm]

    def reduce(self, lam_g: np.ndarray) -> np.ndarray:
        """Multipliers of the whole NLP's rows restricted to the working rows."""
        return np.asarray(lam_g, dtype=float)[self.row_map()]

    def lift(self, sol: Mapping[str, Any], grids: Mapping[str, np.ndarray]
             ) -> dict[str, Any]:
        """IPOPT's solution of the working NLP as a solution of the whole NLP: x and
        lam_x as they are, every row's value (the working grids' rows re-evaluated on the
        whole grid), the multipliers scattered onto their rows (zero off the set), and
        lam_p onto the whole parameter vector."""
        x = np.array(sol["x"]).ravel()
        rm = self.row_map()
        g = np.zeros(len(self.full.g_names))
        g[rm] = np.array(sol["g"]).ravel()
        for key, (s, t2) in self.samples(x, grids).items():
            sl = self.block(self.full, key)
            g[sl] = s if self._constraint(key) else s - t2
        lam_g = np.zeros(g.size)
        lam_g[rm] = np.array(sol["lam_g"]).ravel()
        lam_p_w = np.array(sol["lam_p"]).ravel()
        lam_p = np.zeros(sum(s.stop - s.start for s in self.full.param_slices.values()))
        for key, fs in self.full.param_slices.items():
            ws = self.work.param_slices[key]
            if key in self.rows:
                part = np.zeros(fs.stop - fs.start)
                part[self.rows[key]] = lam_p_w[ws]
                lam_p[fs] = part
            else:
                lam_p[fs] = lam_p_w[ws]
        return {"x": x, "f": sol["f"], "g": g, "lam_x": np.array(sol["lam_x"]).ravel(),
                "lam_g": lam_g, "lam_p": lam_p}
