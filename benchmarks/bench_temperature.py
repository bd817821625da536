"""Time the material fit and a temperature sweep of an optimisation; print tables.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_temperature.py [--quick]``

1. ``mountopt.material.fit`` of 5 temperatures x 40 frequencies (the shipped
   SYNTHETIC DMA set, and noiseless data of known parameters), each law, the
   default 4 starts: wall time (target <= 2 s), IPOPT status, rms of the log
   residuals.
2. A sweep of the ``hf_force`` optimisation over the mount temperature
   (``mounts.*.temperature`` at -20, 0, 23, 40, 60 degC): the temperature is a
   parameter of the built NLP, so the sweep builds and compiles it once
   (counted: NLP builds, C compiles into a fresh cache).
"""

from __future__ import annotations

import argparse
import importlib
import math
import shutil
import tempfile
import time

import numpy as np
import pandas as pd
from mountopt.problems import hf_force

import mountopt as mo
from mountopt.design import default_jit
from mountopt.physics.modulus_laws import law_modulus, wlf_shift
from mountopt.studies import sweep

TEMPERATURES_C = (-20.0, 0.0, 23.0, 40.0, 60.0)
nlp_module = importlib.import_module("mountopt.design.nlp")
solve_module = importlib.import_module("mountopt.design.solve")


def known_data(law: str) -> pd.DataFrame:
    truth = ({"E0": 5.5e6, "E_inf": 100e6, "tau": 1e-6, "alpha": 0.4} if law != "two_fractional"
             else {"E0": 5.5e6, "E_alpha": 0.23e6, "E_beta": 331e6, "tau": 1e-9, "alpha": 0.1,
                   "beta": 0.3})
    f = np.logspace(-1, 2, 40)
    rows = []
    for Tc in TEMPERATURES_C:
        re, im = law_modulus(law, truth, 2 * math.pi * wlf_shift(Tc + 273.15, 296.15, 6.2,
                                                                 145.0) * f)
        rows.append(pd.DataFrame(dict(frequency_hz=f, temperature_c=Tc, storage_pa=re,
                                      loss_pa=im)))
    return pd.concat(rows, ignore_index=True)


def bench_fit() -> None:
    print("material fit, 5 temperatures x 40 frequencies (200 rows), 4 starts")
    print(f"{'data':<26}{'law':<18}{'wall [s]':>9}  {'IPOPT':<26}{'rms log':>10}")
    for label, data in (("synthetic_dma.csv", mo.material.SYNTHETIC_DMA), ("noiseless", None)):
        for law in ("fractional_zener", "two_fractional"):
            d = known_data(law) if data is None else data
            t = time.perf_counter()
            res = mo.material.fit(d, law=law)
            wall = time.perf_counter() - t
            print(f"{label:<26}{law:<18}{wall:>9.2f}  {res.status:<26}{res.rms:>10.3g}")


def bench_temperature_sweep(n_elements: int, n_freq: int) -> None:
    jit = default_jit(None)
    cache = tempfile.mkdtemp(prefix="mountopt-bench-")
    problem = hf_force.make_problem(n_elements=n_elements, n_frequencies=n_freq)
    counts = {"builds": 0, "compiles": 0}
    build, compiled = nlp_module._build, solve_module.compiled_nlp

    def counted_build(p):
        counts["builds"] += 1
        return build(p)

    def counted_compile(*a, **k):
        fun, info = compiled(*a, **k)
        counts["compiles"] += 0 if info["cached"] else 1
        return fun, info

    nlp_module._build, solve_module.compiled_nlp = counted_build, counted_compile
    try:
        t = time.perf_counter()
        res = sweep(problem, {"mounts.*.temperature": [T + 273.15 for T in TEMPERATURES_C]},
                    executor="serial", progress=False, jit=jit, cache_dir=cache)
        wall = time.perf_counter() - t
    finally:
        nlp_module._build, solve_module.compiled_nlp = build, compiled
        shutil.rmtree(cache, ignore_errors=True)
    print(f"\nsweep of the hf_force optimisation over the mounts' temperature, N = {n_elements}, "
          f"{n_freq} band frequencies, {'compiled (fresh cache)' if jit else 'interpreted'}")
    print(f"NLP builds {counts['builds']}, C compiles {counts['compiles']}, wall {wall:.1f} s")
    df = res.frame
    cols = ["objective", "success", "status"]
    print(f"{'T [degC]':>9}{'peak |F_T|/F at optimum':>25}{'solved':>8}  status")
    for Tc, (_, r) in zip(TEMPERATURES_C, df[cols].iterrows()):
        print(f"{Tc:>9g}{r['objective']:>25.5g}{str(bool(r['success'])):>8}  {r['status']}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N = 20, 100 band frequencies")
    ap.add_argument("--fit-only", action="store_true", help="only the fit timing (1.)")
    args = ap.parse_args()
    bench_fit()
    if not args.fit_only:
        bench_temperature_sweep(*((20, 100) if args.quick else (80, 200)))


if __name__ == "__main__":
    main()
