"""The hf_force problem held in six scenarios: three temperatures x two E0 tolerances (issue 14).

The nominal ``hf_force`` optimum sits on the 5 mm sag limit, so a produced
part with a softer compound sags more than allowed. Here the same objective
and constraints hold in every scenario of

- the mount temperature at -20, 23 and 60 °C (the WLF shift of the elastomer,
  ``mounts.*.temperature``), times
- the static modulus E0 at 0.85 and 1.15 of the designed value (a ±15 %
  part-to-part tolerance; it scales the design variable E0),

with the worst case over the six scenarios as the objective (the peak
transmitted force over 1-5 kHz, in one epigraph over scenarios and
frequencies). The isolation band of the powertrain modes (5-14 Hz) is a
specification at room temperature and nominal compound: it is imposed at the
nominal vehicle only (``nominal_only``); with it imposed in every scenario
(10 elements, 60 frequencies) IPOPT reports a locally infeasible problem after
1356 iterations: the cold, stiff corner keeps its highest mode at 14.2 Hz while
the hot, soft one is down at 7.5 Hz, and the sag limit holds the soft corner up.

The problem is defined once, in ``robust_hf.toml``; :func:`make_problem` reads it
(:func:`scenarios` gives its six scenarios).

Run: ``mountopt optimize robust_hf --out results/`` or ``python problems/robust_hf.py``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from mountopt.cli import solve_and_report
from mountopt.design import DesignProblem
from mountopt.io.problem_file import problem_from_file
from mountopt.vehicle import Vehicle

FILE = Path(__file__).with_suffix(".toml")
"""The problem file: the one definition of this problem."""


def scenarios() -> list:
    """The six scenarios: temperatures [°C] x E0 factors (the file's)."""
    return list(make_problem().scenarios)


def make_problem(vehicle: Vehicle | None = None, *, n_elements: int | None = None,
                 n_frequencies: int | None = None, aggregate: str | None = None
                 ) -> DesignProblem:
    """The robust HF-force problem of :data:`FILE` on ``vehicle`` (default the file's,
    the paper preset); ``n_elements``, the peak's ``n_frequencies`` and ``aggregate``
    default to the file's (80, 500, "worst")."""
    changes = {} if aggregate is None else {"aggregate": aggregate}
    return problem_from_file(FILE, vehicle, n_elements=n_elements,
                             sizes={"PeakForce": {"n_frequencies": n_frequencies}},
                             **changes)


def main(argv: Sequence[str] | None = None) -> int:
    """Solve, print the before/after table, the scenario table and the KKT check."""
    return solve_and_report(make_problem, argv, __doc__.splitlines()[0], "robust_hf")


if __name__ == "__main__":
    raise SystemExit(main())
