"""Helpers of the runnable problems (``problems/``) and of ``mountopt optimize NAME``."""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from .kkt import KKTReport, kkt_check
from .result import OptimizationResult

__all__ = ["load_problem", "available_problems", "run_problem", "problem_arguments",
           "default_jit", "report_and_plot"]


def load_problem(name: str) -> Any:
    """The problem module ``mountopt.problems.<name>``.

    If ``mountopt.problems`` is not installed (it maps the repository folder
    ``problems/``), that folder is registered as the package first.
    """
    import importlib
    import sys
    import types
    from pathlib import Path
    if not re.fullmatch(r"[a-z_][a-z0-9_]*", name):
        raise ValueError(f"problem name must be a module name like 'hf_force'; got {name!r}.")
    try:
        importlib.import_module("mountopt.problems")
    except ModuleNotFoundError:
        folder = Path(__file__).resolve().parent.parent / "problems"
        pkg = types.ModuleType("mountopt.problems")
        pkg.__path__ = [str(folder)]
        sys.modules["mountopt.problems"] = pkg
    try:
        return importlib.import_module(f"mountopt.problems.{name}")
    except ModuleNotFoundError as err:
        if err.name != f"mountopt.problems.{name}":
            raise
        raise ValueError(f"no problem {name!r}; available: {available_problems()}") from None


def available_problems() -> list[str]:
    """Names of the runnable problems (modules of ``mountopt.problems``)."""
    import pkgutil
    from pathlib import Path
    try:
        import mountopt.problems as pkg
        paths = list(pkg.__path__)
    except ImportError:
        paths = [str(Path(__file__).resolve().parent.parent / "problems")]
    return sorted(m.name for m in pkgutil.iter_modules(paths) if not m.name.startswith("_"))


def run_problem(name: str, argv: Sequence[str] | None = None) -> int:
    """Run problem ``name`` (``mountopt optimize NAME [options]``); returns the exit code."""
    return int(load_problem(name).main(argv) or 0)


def problem_arguments(description: str) -> Any:
    """The common argparse parser of the problem scripts."""
    import argparse
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--out", default=None, help="directory for the before/after plots")
    ap.add_argument("--quiet", action="store_true", help="no IPOPT iteration log")
    ap.add_argument("--jit", dest="jit", action="store_true", default=None,
                    help="compile the NLP with gcc (cached on disk; default if gcc exists)")
    ap.add_argument("--no-jit", dest="jit", action="store_false", help="interpreted CasADi")
    ap.add_argument("--max-iter", type=int, default=None, help="IPOPT max_iter")
    ap.add_argument("--n-elements", type=int, default=80,
                    help="chain elements N per mount (default 80)")
    ap.add_argument("--n-frequencies", type=int, default=500,
                    help="grid points of the 1-5 kHz band (default 500)")
    return ap


def default_jit(flag: bool | None) -> bool:
    """``--jit`` / ``--no-jit``, else on when gcc is available."""
    import shutil
    return shutil.which("gcc") is not None if flag is None else bool(flag)


def report_and_plot(result: OptimizationResult, out: str | None, stem: str,
                    with_kkt: bool = True) -> KKTReport | None:
    """Print the before/after table (and the KKT check); save the plots under ``out``."""
    print(result.table())
    kkt = None
    if with_kkt and result.success:
        kkt = kkt_check(result)
        print(f"  KKT check (own central differences): stationarity {kkt.stationarity:.2e} "
              f"(|grad J| {kkt.gradient_norm:.2e}), feasibility {kkt.feasibility:.2e}, "
              f"complementarity {kkt.complementarity:.2e}, sign {kkt.sign:.2e} -> "
              f"{'OK' if kkt.ok else 'NOT OK'} (tol {kkt.tol:g})")
        print(f"  objective: solver {result.fun:.6g}, re-evaluated {result.objective_after:.6g},"
              f" grids twice as fine {result.objective_fine:.6g} "
              f"(rel. diff {result.objective_fine / result.fun - 1:+.2e})")
    if out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        os.makedirs(out, exist_ok=True)
        axes = result.plot()
        fig = np.atleast_1d(axes)[0].figure
        fig.tight_layout()
        path = os.path.join(out, f"{stem}_before_after.png")
        fig.savefig(path, dpi=120)
        plt.close(fig)
        print(f"  plots: {path}")
    return kkt
