"""Time the studies on each executor and the effect of warm starts; print tables.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_studies.py [--quick]``

1. A 2-D metric sweep (peak HF force and ride comfort of the preset, N = 80)
   serially, in a process pool of 2 and on a local Dask cluster of 2 workers:
   wall time and whether the numbers are identical to the serial run.
2. The Pareto front of ``problems/tradeoff`` (ride comfort against peak HF
   force, 10 design variables, N = 80, compiled when gcc exists) on a coarser
   band grid: warm-started chains against cold starts (IPOPT iterations,
   time), and the pool against the serial run with the same chains.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from mountopt.problems import tradeoff

import mountopt as mo
from mountopt.design import default_jit
from mountopt.metrics import PeakForce, RideComfort
from mountopt.studies import Evaluate, pareto_front, sweep

E0 = "mounts.front_vertical.material.E0"


def bench_sweep(n0: int, n1: int) -> None:
    target = Evaluate(mo.paper_2025(), {"peak": PeakForce(n_frequencies=500),
                                        "a_w": RideComfort()}, n_elements=80)
    axes = {E0: np.linspace(3e6, 9e6, n0), "speed": np.linspace(10, 30, n1)}
    rows = []
    t = time.perf_counter()
    ref = sweep(target, axes, executor="serial", progress=False)
    rows.append(("serial", time.perf_counter() - t, True))
    t = time.perf_counter()
    pooled = sweep(target, axes, executor=2, progress=False)
    rows.append(("process pool (2)", time.perf_counter() - t,
                 all(np.array_equal(pooled.values(c), ref.values(c)) for c in ("peak", "a_w"))))
    try:
        import distributed
    except ImportError:
        distributed = None
    if distributed is not None:
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                      dashboard_address=None) as cl, distributed.Client(cl) as c:
            t = time.perf_counter()
            on_dask = sweep(target, axes, executor=c, progress=False)
            rows.append(("dask local cluster (2)", time.perf_counter() - t,
                         all(np.array_equal(on_dask.values(k), ref.values(k))
                             for k in ("peak", "a_w"))))
    print(f"metric sweep {n0} x {n1} points (peak |F_T| on 500 frequencies + a_w on 240, "
          "N = 80); the pool's time includes starting its workers, the Dask cluster is started "
          "before timing")
    print(f"{'executor':<24}{'wall [s]':>10}{'identical to serial':>22}")
    for name, wall, same in rows:
        print(f"{name:<24}{wall:>10.2f}{str(same):>22}")


def bench_pareto(n_points: int, n_freq: int) -> None:
    problem = tradeoff.make_problem(n_frequencies=n_freq)
    jit = default_jit(None)
    levels = list(np.geomspace(1.0, 0.25, n_points))
    pareto_front(problem, levels=levels[:1], executor="serial", progress=False, jit=jit)
    rows = []
    for label, kw in (("warm chains, serial", dict(executor="serial", chain_length=n_points)),
                      ("cold starts, serial", dict(executor="serial", chain_length=1)),
                      ("warm chains of 3, pool 2", dict(executor=2, chain_length=3)),
                      ("warm chains of 3, serial", dict(executor="serial", chain_length=3))):
        t = time.perf_counter()
        front = pareto_front(problem, levels=levels, progress=False, jit=jit, **kw)
        wall = time.perf_counter() - t
        nit = int(front.frame["nit"].sum())
        rows.append((label, wall, nit, int(front.success.sum()), front))
    print(f"\nPareto front of problems/tradeoff, {n_points} levels 1.0 ... 0.25 of the preset's "
          f"peak, N = 80, {n_freq} band frequencies, {'compiled' if jit else 'interpreted'} "
          "NLP (built once, before timing)")
    print(f"{'run':<28}{'wall [s]':>10}{'IPOPT iter':>12}{'solved':>8}")
    for label, wall, nit, ok, _ in rows:
        print(f"{label:<28}{wall:>10.2f}{nit:>12d}{ok:>8d}/{n_points}")
    a, b = rows[2][4], rows[3][4]
    same = np.array_equal(a.frame["objective"].to_numpy(), b.frame["objective"].to_numpy())
    print(f"pool run identical to the serial run with the same chains: {same}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller studies")
    args = ap.parse_args()
    if args.quick:
        bench_sweep(4, 2)
        bench_pareto(4, 100)
    else:
        bench_sweep(8, 4)
        bench_pareto(8, 200)


if __name__ == "__main__":
    main()
