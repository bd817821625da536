"""Trade ride comfort against the peak force above 1 kHz: a few ε-constraint points.

Minimise the ride-comfort metric of :mod:`ride_comfort` subject to the peak
force of :mod:`hf_force` being at most ε times the preset's, for
ε in :data:`LEVELS`, with the engineering constraints of :mod:`hf_force`.
Each point is warm-started from the previous, looser one; the NLP Functions
are the same for every ε (ε only changes a bound), so the compiled NLP is
built once.

Run: ``mountopt optimize tradeoff --out results/``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from mountopt.problems.hf_force import design_variables, engineering_constraints

from mountopt.constraints import Constraint
from mountopt.design import DesignProblem
from mountopt.objectives import PeakForce, RideComfort
from mountopt.optimize import OptimizationResult, default_jit, kkt_check, problem_arguments, solve
from mountopt.params import Vehicle
from mountopt.presets import paper_2025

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
                     Constraint(PeakForce(n_frequencies=n_frequencies), upper=level,
                                relative=True, name="peak_force")],
        n_elements=n_elements, name=f"tradeoff_eps{level:g}")


def sweep(vehicle: Vehicle | None = None, levels: Sequence[float] = LEVELS, *,
          n_elements: int = 80, n_frequencies: int = 500,
          **solve_options: Any) -> list[OptimizationResult]:
    """Solve one ε-constraint problem per level, each warm-started from the previous."""
    results: list[OptimizationResult] = []
    x0 = None
    for level in levels:
        problem = make_problem(vehicle, level=level, n_elements=n_elements,
                               n_frequencies=n_frequencies)
        r = solve(problem, x0=x0, **solve_options)
        results.append(r)
        x0 = r.x or None
    return results


def front_table(results: Sequence[OptimizationResult]) -> str:
    """The ε points: limit, comfort and peak force before and after, status."""
    r0 = results[0]
    lines = [f"{'eps':>6} {'peak limit':>11} {'a_w [m/s2]':>11} {'peak [N/N]':>11} "
             f"{'status':<28} {'iter':>5} {'time':>6} {'KKT stationarity':>17}",
             f"{'preset':>6} {'':>11} {r0.metrics_before['ride_comfort']:>11.4f} "
             f"{r0.metrics_before['peak_force']:>11.4e}"]
    for r in results:
        lim = next(c.upper for c in r.constraints if c.name == "peak_force")
        eps = lim / r.metrics_before["peak_force"]
        kkt = f"{kkt_check(r).stationarity:.1e}" if r.success else "-"
        lines.append(f"{eps:>6.2f} {lim:>11.4e} {r.metrics_after['ride_comfort']:>11.4f} "
                     f"{r.metrics_after['peak_force']:>11.4e} {r.status:<28} {r.nit:>5d} "
                     f"{r.wall_time:>5.1f}s {kkt:>17}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the sweep, print the front (and each point's table), plot it."""
    args = problem_arguments(__doc__.splitlines()[0]).parse_args(argv)
    options = {} if args.max_iter is None else {"max_iter": args.max_iter}
    results = sweep(n_elements=args.n_elements, n_frequencies=args.n_frequencies,
                    quiet=args.quiet, jit=default_jit(args.jit), options=options)
    for r in results:
        print(r.table(), end="\n\n")
    print(front_table(results))
    if args.out:
        import os

        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        os.makedirs(args.out, exist_ok=True)
        fig, ax = plt.subplots(figsize=(6, 4.5))
        ok = [r for r in results if r.success]
        ax.plot([r.metrics_after["peak_force"] for r in ok],
                [r.metrics_after["ride_comfort"] for r in ok], "o-", color="C3",
                label="ε-constraint optima")
        ax.plot(results[0].metrics_before["peak_force"],
                results[0].metrics_before["ride_comfort"], "ks", label="preset (before)")
        ax.set_xscale("log")
        ax.set_xlabel("peak |F_T| over 1-5 kHz [N/N]")
        ax.set_ylabel("ISO 2631-1 a_w, road C, 20 m/s [m/s²]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "tradeoff_front.png"), dpi=120)
        plt.close(fig)
        for r in ok:
            axes = r.plot()
            f = axes[0].figure
            f.tight_layout()
            f.savefig(os.path.join(args.out, f"{r.problem.name}_before_after.png"), dpi=110)
            plt.close(f)
        print(f"plots: {args.out}")
    return 0 if all(r.success for r in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
