"""Trade ride comfort against the peak force above 1 kHz: a few ε-constraint points.

Minimise the ride-comfort metric of :mod:`ride_comfort` subject to the peak
force of :mod:`hf_force` being at most ε times the preset's, for
ε in :data:`LEVELS`, with the engineering constraints of :mod:`hf_force`.
Each point is warm-started from the previous, looser one; the NLP is the
same for every ε (ε only changes a bound, ``solve(limits=...)``), so it is
built and compiled once. The ε-constraint's 500 rows |F(f_i)|² <= ε² are kept 64 at a
time (``working_rows``, :mod:`mountopt.design.working_set`: the points near or above
the bound are rows, every frequency verified at each optimum), and the tight anchor
of ``mountopt pareto`` (the peak force as the objective) takes its working set too.
:func:`front` is :func:`mountopt.studies.pareto.pareto_front`
at :data:`LEVELS`; ``mountopt pareto`` chooses the levels from two anchor
solves instead.

Run: ``mountopt optimize tradeoff --out results/``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from mountopt.problems.hf_force import design_variables, engineering_constraints

from mountopt.cli import problem_arguments, vehicle_argument
from mountopt.design import Constraint, DesignProblem, default_jit
from mountopt.metrics import PeakForce, RideComfort
from mountopt.studies import ParetoFront, pareto_front
from mountopt.vehicle import Vehicle, paper_2025

LEVELS = (1.0, 0.63, 0.4, 0.25, 0.16)
"""Peak-force limits ε as fractions of the preset's peak, loose to tight."""


def make_problem(vehicle: Vehicle | None = None, *, level: float = 0.4, n_elements: int = 80,
                 n_frequencies: int = 500) -> DesignProblem:
    """Minimise ride comfort with the HF peak force at most ``level`` x the preset's."""
    return DesignProblem(
        vehicle=vehicle or paper_2025(),
        variables=design_variables(),
        objective=RideComfort(road="average", speeds=20.0),
        constraints=[*engineering_constraints(),
                     Constraint(PeakForce(n_frequencies=n_frequencies, working_rows=64),
                                upper=level, relative=True, name="peak_force")],
        n_elements=n_elements, name="tradeoff")


def front(vehicle: Vehicle | None = None, levels: Sequence[float] = LEVELS, *,
          n_elements: int = 80, n_frequencies: int = 500, executor: Any = "serial",
          **solve_options: Any) -> ParetoFront:
    """The ε-constraint points at ``levels``, loose to tight, each warm-started from the
    previous (:func:`mountopt.studies.pareto.pareto_front` with one chain)."""
    return pareto_front(make_problem(vehicle, n_elements=n_elements,
                                     n_frequencies=n_frequencies),
                        levels=levels, executor=executor, chain_length=len(levels),
                        progress=False, **solve_options)


def main(argv: Sequence[str] | None = None) -> int:
    """Trace the front, print it (and each point's table), plot it."""
    ap = problem_arguments(__doc__.splitlines()[0])
    ap.add_argument("--executor", default="serial",
                    help="serial (default: one warm-started chain), process, or a worker count")
    args = ap.parse_args(argv)
    options = {} if args.max_iter is None else {"max_iter": args.max_iter}
    executor = int(args.executor) if args.executor.isdigit() else args.executor
    fr = front(vehicle_argument(args), n_elements=args.n_elements,
               n_frequencies=args.n_frequencies, executor=executor, quiet=args.quiet,
               jit=default_jit(args.jit), options=options)
    for r in fr.results:
        if r is not None:
            print(r.table(), end="\n\n")
    print(fr.table())
    if args.out:
        import os

        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        os.makedirs(args.out, exist_ok=True)
        ax = fr.plot()
        ax.figure.tight_layout()
        ax.figure.savefig(os.path.join(args.out, "tradeoff_front.png"), dpi=120)
        plt.close(ax.figure)
        fr.save(args.out)
        for r in fr.results:
            if r is not None and r.success:
                axes = r.plot()
                f = axes[0].figure
                f.tight_layout()
                f.savefig(os.path.join(args.out, f"{r.problem.name}_eps{r.limits['peak_force']:g}"
                                       "_before_after.png"), dpi=110)
                plt.close(f)
        print(f"front, point archives and plots: {args.out}")
    return 0 if fr.success.all() else 1


if __name__ == "__main__":
    raise SystemExit(main())
