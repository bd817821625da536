"""Time the studies on each executor and the effect of warm starts; print tables.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_studies.py [--quick]``

1. A 2-D metric sweep (peak HF force and ride comfort of the preset, N = 80)
   serially, in a process pool of 2 and on a local Dask cluster of 2 workers:
   wall time and whether the numbers are identical to the serial run.
2. The Pareto front of ``problems/tradeoff`` (ride comfort against peak HF
   force, 10 design variables, N = 80, compiled when gcc exists) on a coarser
   band grid: warm-started chains against cold starts (IPOPT iterations,
   time), and the pool against the serial run with the same chains.
3. A sweep of the ``tradeoff`` optimisation over the forward speed: the speed
   is an NLP parameter (``solve(..., fixed={"speed": V})``), so the sweep builds
   and compiles the NLP once (counted: NLP builds, C compiles into a fresh
   cache, IPOPT solver objects), against a rebuilt problem per speed
   (``with_speed(problem, V)``), which builds every time and, since the graph
   holds no speed, still compiles once.
"""

from __future__ import annotations

import argparse
import importlib
import shutil
import tempfile
import time

import numpy as np
from mountopt.problems import tradeoff

import mountopt as mo
from mountopt.design import default_jit
from mountopt.design.solve import solve
from mountopt.metrics import PeakForce, RideComfort
from mountopt.studies import Evaluate, pareto_front, sweep
from mountopt.studies.sweep_targets import with_speed

E0 = "mounts.front_vertical.material.E0"
nlp_module = importlib.import_module("mountopt.design.nlp")
solve_module = importlib.import_module("mountopt.design.solve")    # not the function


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


class _Counter:
    """Counts NLP builds, C compiles and IPOPT solver objects (serial runs, this process)."""

    def __init__(self) -> None:
        self.builds = self.compiles = self.solvers = 0
        self._saved = (nlp_module._build, solve_module.compiled_nlp, solve_module._new_solver)

    def __enter__(self) -> _Counter:
        build, compiled, new_solver = self._saved

        def counted_build(problem):
            self.builds += 1
            return build(problem)

        def counted_compile(*a, **k):
            fun, info = compiled(*a, **k)
            self.compiles += 0 if info["cached"] else 1
            return fun, info

        def counted_solver(*a, **k):
            self.solvers += 1
            return new_solver(*a, **k)

        nlp_module._build = counted_build
        solve_module.compiled_nlp = counted_compile
        solve_module._new_solver = counted_solver
        return self

    def __exit__(self, *exc) -> None:
        nlp_module._build, solve_module.compiled_nlp, solve_module._new_solver = self._saved


def bench_speed_sweep(speeds: list[float], n_freq: int) -> None:
    jit = default_jit(None)
    rows = []
    for label in ("speed as NLP parameter (sweep)", "problem rebuilt per speed"):
        cache = tempfile.mkdtemp(prefix="mountopt-bench-")      # the one compile is counted
        problem = tradeoff.make_problem(n_frequencies=n_freq)
        t = time.perf_counter()
        with _Counter() as c:
            if label.startswith("speed"):
                res = sweep(problem, {"speed": speeds}, executor="serial", progress=False,
                            jit=jit, cache_dir=cache)
                objective, ok = list(res.values("objective")), int(res.success.sum())
            else:
                rs = [solve(with_speed(problem, V), quiet=True, jit=jit, cache_dir=cache)
                      for V in speeds]
                objective, ok = [r.objective_after for r in rs], sum(r.success for r in rs)
        rows.append((label, c.builds, c.compiles, c.solvers, time.perf_counter() - t, ok,
                     objective))
        shutil.rmtree(cache, ignore_errors=True)
    print(f"\nspeed sweep of the problems/tradeoff optimisation, V = "
          f"{', '.join(f'{v:g}' for v in speeds)} m/s, N = 80, {n_freq} band frequencies, "
          f"{'compiled (fresh cache)' if jit else 'interpreted'}")
    print(f"{'run':<32}{'NLP builds':>11}{'compiles':>10}{'solvers':>9}{'wall [s]':>10}"
          f"{'solved':>8}")
    for label, b, cm, sv, wall, ok, _ in rows:
        print(f"{label:<32}{b:>11d}{cm:>10d}{sv:>9d}{wall:>10.2f}{ok:>6d}/{len(speeds)}")
    print("solvers: IPOPT solver objects, one per option set (the sweep's warm starts add "
          "WARM_START_OPTIONS); each wraps the one compiled library")
    for label, *_, objective in rows:
        print(f"a_w at the optimum [m/s^2], {label}: "
              + ", ".join(f"{v:.6f}" for v in objective))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller studies")
    ap.add_argument("--speed-only", action="store_true", help="only the speed sweep (3.)")
    args = ap.parse_args()
    if args.speed_only:
        bench_speed_sweep([10.0, 15.0, 20.0, 25.0, 30.0], 100 if args.quick else 200)
    elif args.quick:
        bench_sweep(4, 2)
        bench_pareto(4, 100)
        bench_speed_sweep([10.0, 20.0, 30.0], 100)
    else:
        bench_sweep(8, 4)
        bench_pareto(8, 200)
        bench_speed_sweep([10.0, 15.0, 20.0, 25.0, 30.0], 200)


if __name__ == "__main__":
    main()
