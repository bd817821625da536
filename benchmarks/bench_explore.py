"""Responsiveness of the explorer: a slider move, model evaluation plus drawing.

Drives :class:`mountopt.explorer.app.ExplorerApp` (hf_force's ten design variables, three
built models: spring, chain N = 80, rod) the way a front end does, by setting a slider's
value, and times each move from the assignment to the new PNG and numbers. The split:
evaluation (``ExplorerState.snapshot``: |F_T| on 500 frequencies for each of the three
models, ride comfort on 240, the powertrain modes, every constraint) and drawing
(``ExplorerFigure.draw``: blitted lines, or a redraw of one axes when a curve leaves it, and
the PNG). The budget of the issue is 150 ms per move. The CPU column is this process's CPU
time per move: on a machine whose cores are shared, wall time is larger by the contention
(the 1-minute load average is printed).

Run: ``python benchmarks/bench_explore.py [--moves 8]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from mountopt.explorer.app import ExplorerApp
from mountopt.explorer.state import ExplorerState

BUDGET = 0.150
"""Seconds per slider move (issue 16)."""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--moves", type=int, default=8, help="moves per slider")
    args = ap.parse_args()
    t0 = time.perf_counter()
    app = ExplorerApp(ExplorerState())
    print(f"load average (1 min) of this 2-core machine: {os.getloadavg()[0]:.1f}")
    print(f"app start (build 3 models, first evaluation, first full draw): "
          f"{time.perf_counter() - t0:.2f} s\n")
    timings: dict[str, list[tuple[float, float, float, bool, float]]] = {}
    snapshot, draw = app.state.snapshot, app.figure.draw
    split: dict[str, float] = {}

    def timed_snapshot():
        t = time.perf_counter()
        out = snapshot()
        split["eval"] = time.perf_counter() - t
        return out

    def timed_draw(snap):
        n = app.figure.full_draws + app.figure.axes_redraws
        t = time.perf_counter()
        out = draw(snap)
        split["draw"] = time.perf_counter() - t
        split["full"] = app.figure.full_draws + app.figure.axes_redraws > n
        return out

    app.state.snapshot, app.figure.draw = timed_snapshot, timed_draw
    sliders = [*app.sliders.items(), ("speed", app.speed)]
    for name, s in sliders:
        values = np.linspace(s.min, s.max, args.moves + 2)[1:-1]
        rows = []
        for v in values:
            t, c = time.perf_counter(), time.process_time()
            s.value = float(v)
            total, cpu = time.perf_counter() - t, time.process_time() - c
            rows.append((total, split["eval"], split["draw"], bool(split["full"]), cpu))
        timings[name] = rows
    head = (f"{'slider':<20}{'moves':>6}{'eval med':>10}{'draw med':>10}{'total med':>11}"
            f"{'total max':>11}{'CPU med':>10}{'axes redrawn':>14}{'<= 150 ms':>11}")
    print(head)
    print("-" * len(head))
    every, cpus = [], []
    for name, rows in timings.items():
        tot = [r[0] for r in rows]
        every += tot
        cpus += [r[4] for r in rows]
        print(f"{name:<20}{len(rows):>6}{1e3 * statistics.median(r[1] for r in rows):>8.1f}ms"
              f"{1e3 * statistics.median(r[2] for r in rows):>8.1f}ms"
              f"{1e3 * statistics.median(tot):>9.1f}ms{1e3 * max(tot):>9.1f}ms"
              f"{1e3 * statistics.median(r[4] for r in rows):>8.1f}ms"
              f"{sum(r[3] for r in rows):>14d}{sum(t <= BUDGET for t in tot):>8d}/{len(tot)}")
    print("-" * len(head))
    print(f"all {len(every)} moves: median {1e3 * statistics.median(every):.1f} ms, "
          f"95th percentile {1e3 * float(np.percentile(every, 95)):.1f} ms, max "
          f"{1e3 * max(every):.1f} ms; {sum(t <= BUDGET for t in every)}/{len(every)} within "
          f"{BUDGET * 1e3:.0f} ms")
    print(f"CPU time of this process per move: median {1e3 * statistics.median(cpus):.1f} ms "
          f"(wall time exceeds it when the machine's cores are shared; the models are "
          f"{'compiled (gcc)' if app.state.jit else 'interpreted'})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
