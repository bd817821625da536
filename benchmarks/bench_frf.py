"""Timing of a frequency response: value and value + reverse-mode gradient.

Run: ``python benchmarks/bench_frf.py [--quick]``. Prints a table for 1000
log-spaced frequencies from 0.1 Hz to 5 kHz and N = 0, 10, 80, 320, 1000,
4000: a value evaluation (all 8 DOFs and F_T, road input) and a value +
gradient of J = Σ|F_T|² with respect to 10 parameters, interpreted and with
JIT (gcc -O1), the dense oracle of ``tests/`` at N = 80, and the peak memory
of a value + gradient evaluation at N = 80 (in a fresh process). The blocks row:
the same at N = 80 with all four mounts bonded blocks (MODEL.md section 13: a
compression and a shear element per mount, twice the elements), against the pads
(``--blocks-only`` prints just these two rows). The frame row: the same at N = 80 on the
beam preset's flexible frame with 12 modes (MODEL.md section 14; the modes condensed out
exactly onto one force per sprung attachment, 8 -> 14 unknowns), against the rigid frame
(``--frame-only``).

The blocks and frame rows also time ``PlanarModel.frequency_response`` (``response``): the
call a user makes, every DOF, force and receiver as a result object at p0.

The value and gradient times of the N table are the best of several runs in CPU time of
this process (``time.process_time``), not wall time: on the shared two-core machine at a
load of 7 a process gets a quarter of a core, so a wall time is mostly the wait for it,
and the best of seven wall times caught one row at its CPU time (pads 3.2 ms) and the
other at five times that (blocks 17.1 ms against 5.0 ms of CPU). The paired rows (blocks,
frame) alternate single calls of the two models and give the median of the per-pair
ratios (:func:`paired_rows`). The build times are wall times (they include gcc, a child
process).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

from mountopt import paper_2025, paper_2025_blocks, uniform_beam_frame
from mountopt.physics import PlanarModel

F = np.logspace(-1, np.log10(5000), 1000)
PARAMS = ["k_f", "c_r", "m_p", "I_p", "mounts.front_vertical.D", "mounts.rear_vertical.h",
          "mounts.front_horizontal.material.E0", "mounts.rear_horizontal.material.E_beta",
          "mounts.front_vertical.on_powertrain.x", "phi"]


def functions(model: PlanarModel) -> tuple[ca.Function, ca.Function]:
    """(value, value + gradient) Functions of the 10 design parameters."""
    idx = [model.parameter_names.index(n) for n in PARAMS]
    x = ca.MX.sym("x", len(idx))
    p = ca.MX(ca.DM(model.p0))
    for k, i in enumerate(idx):
        p[i] = x[k]
    out = model.frf(F.size)(p, ca.DM(F).T, 30.0, ca.DM([1, 0, 0, 0]))
    J = ca.sumsqr(out[2]) + ca.sumsqr(out[3])
    value = ca.Function("value", [x], [J, out[0], out[1]])
    grad = ca.Function("grad", [x], [J, ca.gradient(J, x)])
    return value, grad, model.p0[idx]


def best_of(fun, arg, repeat: int) -> float:
    """The least CPU time [s] of ``repeat`` calls (after one untimed call)."""
    fun(arg)
    times = []
    for _ in range(repeat):
        t = time.process_time()
        fun(arg)
        times.append(time.process_time() - t)
    return min(times)


def memory_probe() -> None:
    import resource
    model = PlanarModel(paper_2025(), "chain", 80)
    _, grad, x0 = functions(model)
    grad(x0)
    print(json.dumps({"maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))


def dense_oracle_time(n_freq: int) -> float:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "support"))
    import oracle
    veh = paper_2025()
    f = F[:: max(1, F.size // n_freq)]
    t = time.perf_counter()
    oracle.response(veh, f, 30.0, "road", "chain", 80)
    return (time.perf_counter() - t) * F.size / f.size


def timing_row(vehicle, N: int, jits: tuple[bool, ...], repeat: int) -> dict:
    """Build, value and value + gradient times [s] of ``vehicle`` at N, per JIT setting."""
    row: dict = {"N": N}
    for jit in jits:
        t = time.perf_counter()
        model = PlanarModel(vehicle, "chain", N, jit=jit)
        value, grad, x0 = functions(model)
        value(x0)
        grad(x0)
        tag = "jit" if jit else "interp"
        row[f"build_{tag}"] = time.perf_counter() - t
        row[f"value_{tag}"] = best_of(value, x0, repeat)
        row[f"grad_{tag}"] = best_of(grad, x0, repeat)
    return row


def paired_rows(va, vb, jits: tuple[bool, ...], pairs: int = 120) -> tuple[dict, dict, dict]:
    """Build, value, value + gradient and ``frequency_response`` times [s] of two vehicles at
    N = 80, timed in alternation: ``pairs`` pairs of one call of each, back to back. Each
    row holds the median CPU time of its calls, and the third dict the median and the
    quartiles of the per-pair ratio b/a. On this shared machine a process's speed drifts
    by up to a factor of two between runs and within one (the same code's rigid value
    took 3.1 ms in one process and 6.3 ms in the next); the two calls of a pair see the
    same machine, so their ratio is stable to about ±0.03 where a ratio of best-of-n
    times moved by ±0.1 between runs."""
    rows: list[dict] = [{"N": 80}, {"N": 80}]
    ratios: dict = {}
    for jit in jits:
        tag = "jit" if jit else "interp"
        funs = []
        for row, vehicle in zip(rows, (va, vb)):
            t = time.perf_counter()
            model = PlanarModel(vehicle, "chain", 80, jit=jit)
            value, grad, x0 = functions(model)
            value(x0)
            grad(x0)
            model.frequency_response(F)
            row[f"build_{tag}"] = time.perf_counter() - t
            funs.append({"value": lambda v=value, x=x0: v(x),
                         "grad": lambda g=grad, x=x0: g(x),
                         "response": lambda m=model: m.frequency_response(F)})
        for kind in ("value", "grad", "response"):
            n = pairs if kind != "grad" or jit else pairs // 3
            t_ab: list[list[float]] = [[], []]
            for _ in range(n):
                for k, fun in enumerate(funs):
                    t = time.process_time()
                    fun[kind]()
                    t_ab[k].append(time.process_time() - t)
            a, b = np.array(t_ab[0]), np.array(t_ab[1])
            rows[0][f"{kind}_{tag}"] = float(np.median(a))
            rows[1][f"{kind}_{tag}"] = float(np.median(b))
            ratios[f"{kind}_{tag}"] = np.percentile(b / a, [50, 25, 75])
    return rows[0], rows[1], ratios


def _print_pair(title: str, names: tuple[str, str], a: dict, b: dict, ratios: dict) -> None:
    cols = [k for k in a if k != "N"]
    print(title)
    print(f"{'':>8}" + "".join(f"{c:>16}" for c in cols))
    for name, r in zip(names, (a, b)):
        print(f"{name:>8}" + "".join(f"{1e3 * r[c]:>16.1f}" for c in cols))
    print(f"{'ratio':>8}" + "".join(f"{ratios[c][0]:>16.2f}" if c in ratios
                                    else f"{b[c] / a[c]:>16.2f}" for c in cols))
    print(f"{'IQR':>8}" + "".join(f"{ratios[c][1]:>8.2f}-{ratios[c][2]:<7.2f}" if c in ratios
                                  else f"{'':>16}" for c in cols))


def blocks_rows(jits: tuple[bool, ...], pairs: int) -> None:
    """Pads and bonded blocks at N = 80, and their ratio."""
    pads, blocks, ratios = paired_rows(paper_2025(), paper_2025_blocks(), jits, pairs)
    _print_pair(f"\nN = 80, times in ms (CPU: medians of {pairs} alternating pairs of calls; "
                "builds wall; ratio: median and quartiles of the per-pair ratio): pads "
                "against bonded blocks (compression + shear per mount)", ("pads", "blocks"),
                pads, blocks, ratios)


def frame_rows(jits: tuple[bool, ...], pairs: int) -> None:
    """Rigid frame against the beam preset's 12 frame modes at N = 80, and their ratio."""
    base = paper_2025()
    flex = dataclasses.replace(base, frame=uniform_beam_frame(base, n_modes=12))
    rigid, frame, ratios = paired_rows(base, flex, jits, pairs)
    _print_pair(f"\nN = 80, times in ms (CPU: medians of {pairs} alternating pairs of calls; "
                "builds wall; ratio: median and quartiles of the per-pair ratio): rigid frame "
                "against 12 frame modes (condensed onto 6 attachment forces: 8 -> 14 "
                "unknowns)", ("rigid", "frame"), rigid, frame, ratios)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="no JIT, fewer repeats")
    ap.add_argument("--blocks-only", action="store_true",
                    help="only the pads and bonded-blocks rows at N = 80")
    ap.add_argument("--frame-only", action="store_true",
                    help="only the rigid and flexible-frame rows at N = 80")
    ap.add_argument("--memory-probe", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.memory_probe:
        memory_probe()
        return
    repeat = 3 if args.quick else 7
    jits = (False,) if args.quick else (False, True)
    pairs = 40 if args.quick else 120
    if args.blocks_only:
        blocks_rows(jits, pairs)
        return
    if args.frame_only:
        frame_rows(jits, pairs)
        return
    rows = [timing_row(paper_2025(), N, jits, repeat) for N in (0, 10, 80, 320, 1000, 4000)]
    cols = [k for k in rows[0] if k != "N"]
    print(f"1000 log-spaced frequencies 0.1 Hz - 5 kHz, road input; times in ms "
          f"(best of {repeat}, CPU; builds wall); gradient w.r.t. {len(PARAMS)} parameters")
    print(f"{'N':>6}" + "".join(f"{c:>16}" for c in cols))
    for r in rows:
        print(f"{r['N']:>6}" + "".join(f"{1e3 * r[c]:>16.1f}" for c in cols))
    ref = {r["N"]: r for r in rows}
    v80 = ref[80]["value_interp"]
    dense = dense_oracle_time(100)
    print(f"\ndense oracle (numpy, all 8 + 4N = 328 DOFs) at N = 80: {1e3 * dense:.0f} ms "
          f"(extrapolated from 100 frequencies) -> {dense / v80:.0f}x the model's value time")
    print(f"gradient / value at N = 80 (interpreted): {ref[80]['grad_interp'] / v80:.2f}")
    print(f"time N = 4000 / N = 10 (value, interpreted): "
          f"{ref[4000]['value_interp'] / ref[10]['value_interp']:.2f}")
    out = subprocess.run([sys.executable, __file__, "--memory-probe"], capture_output=True,
                         text=True, check=True)
    mem = json.loads(out.stdout.strip().splitlines()[-1])["maxrss_mb"]
    print(f"peak memory of a process doing a value + gradient at N = 80: {mem:.0f} MB")
    blocks_rows(jits, pairs)
    frame_rows(jits, pairs)


if __name__ == "__main__":
    main()
