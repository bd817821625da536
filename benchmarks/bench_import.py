"""Time of ``import mountopt`` and of the first use of each layer (fresh interpreters).

Run: ``python benchmarks/bench_import.py``. Each row is the median of 5 fresh
``python -c`` runs, less the start-up of an empty interpreter.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time

CASES = [
    ("import mountopt", "import mountopt"),
    ("mo.PlanarModel (physics)", "import mountopt as mo; mo.PlanarModel"),
    ("mo.PeakForce (metrics)", "import mountopt as mo; mo.PeakForce"),
    ("mo.solve (design)", "import mountopt as mo; mo.solve"),
    ("mo.sweep (studies)", "import mountopt as mo; mo.sweep"),
]


def wall(code: str, n: int = 5) -> float:
    times = []
    for _ in range(n):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    base = wall("pass")
    print(f"{'what':32s} {'time [s]':>10s}   (interpreter start-up {base:.3f} s subtracted)")
    for label, code in CASES:
        print(f"{label:32s} {wall(code) - base:10.3f}")


if __name__ == "__main__":
    main()
