"""Timing of transient responses and of the pothole-constrained optimisation.

Run: ``python benchmarks/bench_transient.py [--quick]``. Prints a table:

- a 2 s record sampled at 20 kHz (dt = 50 µs, 40 000 samples) of the preset
  through the 50 mm, 0.5 m pothole at 15 m/s, N = 80 chain mounts,
  interpreted (no JIT): the response alone (``check=False``) and with the
  doubling check (record and bandwidth doubled, the reported tolerance);
  the bandwidth kept is the automatic one (the road content above it is
  negligible), the 20 kHz sampling is an inverse FFT of zero-padded samples;
- the automatic record (length and bandwidth from the model);
- ``--quick`` skips the rest: the Excursion constraint rows (4 mounts × 200
  times) and their Jacobian on the graph, and
  ``problems/hf_force_with_pothole`` solved with the compiled NLP (the
  compilation is cached on disk; its time is reported apart).
"""

from __future__ import annotations

import argparse
import time

import casadi as ca
import numpy as np

from mountopt import paper_2025
from mountopt.metrics.base import GraphContext
from mountopt.metrics.transient_metrics import Excursion
from mountopt.physics import PlanarModel
from mountopt.physics.road_events import Pothole

POTHOLE = Pothole(depth=0.05, length=0.5)


def best_of(fn, repeat: int = 5) -> float:
    """Smallest wall time of ``repeat`` calls [s]."""
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="only the transient responses")
    args = ap.parse_args()
    model = PlanarModel(paper_2025(), n_elements=80)
    rows = []
    r = model.transient(POTHOLE, 15.0, duration=2.0, dt=5e-5, check=False)
    t = best_of(lambda: model.transient(POTHOLE, 15.0, duration=2.0, dt=5e-5, check=False))
    rows.append(("2 s at 20 kHz, N = 80, response", t,
                 f"{r.time.size} samples, {r.record.n_frequencies} frequencies "
                 f"(f_max {r.record.f_max:.0f} Hz)"))
    rc = model.transient(POTHOLE, 15.0, duration=2.0, dt=5e-5)
    t = best_of(lambda: model.transient(POTHOLE, 15.0, duration=2.0, dt=5e-5), 3)
    rows.append(("2 s at 20 kHz, N = 80, + doubling check", t,
                 f"tolerance {rc.tolerance:.2e}"))
    ra = model.transient(POTHOLE, 15.0)
    t = best_of(lambda: model.transient(POTHOLE, 15.0), 3)
    rows.append(("automatic record, + doubling check", t,
                 f"T = {ra.record.duration:g} s, f_max {ra.record.f_max:.0f} Hz, "
                 f"tolerance {ra.tolerance:.2e}"))
    if not args.quick:
        p = ca.MX.sym("p", len(model.p0))
        ctx = GraphContext(model, p)
        rows_ = [Excursion(POTHOLE, 15.0, mount=m).samples(
            ctx, Excursion(POTHOLE, 15.0, mount=m).time_grid(model)) for m in model.mounts]
        g = ca.vertcat(*rows_)
        q, q0 = ctx.parameter_column()
        F = ca.Function("g", [p, q], [g, ca.jacobian(g, p)])
        t = best_of(lambda: F(model.p0, q0), 3)
        rows.append(("Excursion rows + Jacobian (4 x 200), interpreted", t,
                     f"{g.numel()} rows, {len(model.p0)} parameters"))
        from mountopt.problems import hf_force, hf_force_with_pothole

        from mountopt.design import solve
        for mod in (hf_force, hf_force_with_pothole):
            res = solve(mod.make_problem(), quiet=True, jit=True)
            rows.append((f"{mod.__name__.rsplit('.', 1)[1]}, compiled NLP", res.solve_time,
                         f"success {res.success}, {res.nit} iterations, "
                         f"{res.refinements} refinements, build {res.build_time:.1f} s, "
                         f"J {res.objective_before:.3e} -> {res.fun:.3e}"))
    print(f"{'case':<52}{'time [s]':>10}  notes")
    for name, t, note in rows:
        print(f"{name:<52}{t:>10.3f}  {note}")


if __name__ == "__main__":
    main()
