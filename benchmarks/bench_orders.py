"""Benchmark the motor's orders: the Campbell map and the motor_orders optimisation.

``python benchmarks/bench_orders.py [--speeds 500] [--skip-optimisation]
[--problem motor_orders|handlebar_orders]``

Table 1: the Campbell map of the preset motor (orders 1, 24, 48, 96) over
``--speeds`` motor speeds at N = 80 (``model.order_response``: every (order,
speed) point in one call of ``frf_1`` mapped over f, V and u; order 1, a
rotating unbalance, takes two columns per speed), against a frequency
response on as many frequencies as the map has points (4 x 500 = 2000),
interpreted and JIT. Each time is the best of 3 after one warm-up call.
Target: map / response <= 1.5.

Table 2: the ``motor_orders`` problem (N = 80, 81 speeds on the widest (order,
mount) segment, the others in proportion) solved with the compiled NLP, first
(compile or cache lookup) and again (cached). Target: <= 10 s. ``--problem
handlebar_orders``: the same for the handlebar acceleration along the orders on the beam
frame (12 frame modes, every mount's x free; issue 25), target <= 10 s too.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))   # run from a checkout

from mountopt.physics.model import PlanarModel
from mountopt.vehicle import paper_2025


def best_of(fn, repeat: int = 3) -> float:
    fn()                                   # warm-up: JIT compile, map construction
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def campbell_rows(n_speeds: int) -> list[tuple]:
    vehicle = paper_2025()
    rpm = np.linspace(1000.0, 6000.0, n_speeds)
    n_points = len(vehicle.motor.order_numbers) * n_speeds
    f = np.linspace(10.0, 9600.0, n_points)
    rows = []
    for jit in (False, True):
        t0 = time.perf_counter()
        model = PlanarModel(vehicle, n_elements=80, jit=jit)
        build = time.perf_counter() - t0
        t_map = best_of(lambda m=model: m.order_response(rpm=rpm))
        t_frf = best_of(lambda m=model: m.frequency_response(f, excitation="powertrain_moment"))
        rows.append(("jit" if jit else "interpreted", build, n_points, t_map, t_frf,
                     t_map / t_frf))
    return rows


def optimisation_rows(name: str = "motor_orders") -> list[tuple]:
    import importlib

    from mountopt.design.solve import solve
    rows = []
    module = importlib.import_module(f"mountopt.problems.{name}")
    problem = module.make_problem()
    options = dict(getattr(module, "IPOPT_OPTIONS", {}))    # the script's, as it solves
    for label in ("jit (first)", "jit (again)"):
        t0, c0 = time.perf_counter(), time.process_time()
        r = solve(problem, quiet=True, jit=True, options=options)
        rows.append((label, r.build_time, r.nit, r.refinements, r.solve_time,
                     time.perf_counter() - t0, time.process_time() - c0, r.success, r.fun,
                     r.objective_before, problem.objective.unit))
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", type=int, default=500)
    ap.add_argument("--skip-optimisation", action="store_true")
    ap.add_argument("--skip-campbell", action="store_true")
    ap.add_argument("--problem", default="motor_orders",
                    choices=("motor_orders", "handlebar_orders"))
    args = ap.parse_args(argv)
    if not args.skip_campbell:
        print(f"Campbell map: 4 orders x {args.speeds} speeds, N = 80 (best of 3)")
        print(f"{'mode':<12}{'build [s]':>10}{'points':>8}{'map [s]':>9}{'frf [s]':>9}"
              f"{'map/frf':>9}")
        for mode, build, n, tm, tf, ratio in campbell_rows(args.speeds):
            print(f"{mode:<12}{build:>10.2f}{n:>8d}{tm:>9.3f}{tf:>9.3f}{ratio:>9.2f}")
    if args.skip_optimisation:
        return 0
    print(f"\n{args.problem} (N = 80, 10 variables, 81 speeds on the widest segment)")
    print(f"{'run':<13}{'build [s]':>10}{'iters':>7}{'refine':>7}{'solve [s]':>10}"
          f"{'total [s]':>10}{'CPU [s]':>9}  success  objective (before)")
    for (label, build, nit, nref, ts, tot, cpu, ok, fun, before,
         unit) in optimisation_rows(args.problem):
        print(f"{label:<13}{build:>10.2f}{nit:>7d}{nref:>7d}{ts:>10.2f}{tot:>10.2f}{cpu:>9.2f}  "
              f"{str(ok):<7}  {fun:.4e} ({before:.4e}) {unit}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
