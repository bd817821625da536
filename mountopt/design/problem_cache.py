"""What a design problem derives once and keeps: its NLPs and their IPOPT solvers.

A :class:`~mountopt.design.problem.DesignProblem` holds one :class:`ProblemCache`
(``problem.cache``): the plain NLP (:func:`~mountopt.design.nlp.build_nlp`), the
robust NLP over its scenarios (:func:`~mountopt.design.robust_nlp.build_robust_nlp`)
and, for each of the two, a :class:`SolverCache` of the IPOPT solvers made for
it (one per set of options) and of its compiled NLP. Nothing of it is pickled:
everything is rebuilt on first use.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

__all__ = ["MAX_SOLVERS", "SolverCache", "ProblemCache"]

MAX_SOLVERS = 8
"""Solvers kept per NLP; the oldest is dropped when a ninth set of options comes."""


@dataclass
class SolverCache:
    """The IPOPT solvers of one NLP by key (options, jit, cache directory, quiet), and
    its compiled ``(x, p) -> (f, g)`` once a jit solver was made (the start check
    evaluates it)."""

    solvers: dict[Any, tuple[Any, dict[str, Any]]] = field(default_factory=dict)
    compiled: Any = None
    libraries: dict[Any, tuple[Any, dict[str, Any]]] = field(default_factory=dict)
    """The compiled NLPs loaded (:func:`~mountopt.design.compiled.compiled_nlp`: the
    Function and its compile info) by Hessian approximation and cache directory."""

    def get(self, key: Any, make: Callable[[], tuple[Any, dict[str, Any]]]
            ) -> tuple[Any, dict[str, Any]]:
        """The solver and its compile info for ``key``, made by ``make()`` on first use
        (a solver from the cache reports ``cached=True`` in its compile info)."""
        if key in self.solvers:
            solver, info = self.solvers[key]
            return solver, (dict(info, cached=True) if info else info)
        made = make()
        if len(self.solvers) >= MAX_SOLVERS:
            self.solvers.pop(next(iter(self.solvers)))
        self.solvers[key] = made
        return made

    def __len__(self) -> int:
        return len(self.solvers)


@dataclass
class ProblemCache:
    """The objects a problem derives: its NLPs and their solvers (not pickled)."""

    nlp: Any = None                  # mountopt.design.nlp.NLP
    working_nlp: Any = None          # the NLP the solver runs (build_nlp(working=True))
    robust_nlp: Any = None           # mountopt.design.robust_nlp.RobustNLP
    robust_working: Any = None       # the robust NLP IPOPT runs (working=True)
    plain: SolverCache = field(default_factory=SolverCache)
    robust: SolverCache = field(default_factory=SolverCache)

    @property
    def empty(self) -> bool:
        """Nothing built yet."""
        return (self.nlp is None and self.working_nlp is None and self.robust_nlp is None
                and self.robust_working is None and not self.plain.solvers
                and not self.robust.solvers)
