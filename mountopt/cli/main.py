"""The ``mountopt`` command: ``reproduce | frf | converge | modes | optimize | sensitivity |
sweep | pareto | explore | fit-material | transient``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

from mountopt.errors import MountoptError
from mountopt.studies.arguments import (
    ArgumentParser,
    flag_error,
    in_range,
    integer,
    real,
    real_list,
)
from mountopt.vehicle.validation import FIELD_RANGES, SPEED_RANGE

__all__ = ["main"]

_HZ = real(0.0, 1e6, "Hz")                   # a frequency: > 0, at most 1 MHz
_N_ELEMENTS = integer(0, 5000)
_SPEED = in_range(SPEED_RANGE)


def _band(lo_flag: str, hi_flag: str, lo: float, hi: float) -> None:
    if not lo < hi:
        raise flag_error(lo_flag, f"must be below {hi_flag} = {hi:g} Hz; got {lo:g} Hz")


def _vehicle(args: argparse.Namespace):
    from mountopt.vehicle.presets import paper_2025
    path = getattr(args, "vehicle", None)
    if path:
        from mountopt.io.vehicle_file import load_vehicle
        return load_vehicle(path)
    return paper_2025()


def _cmd_reproduce(args: argparse.Namespace) -> int:
    import matplotlib
    matplotlib.use("Agg")
    from mountopt.studies.reproduce import reproduce
    if args.preset == "calibrated":
        if getattr(args, "vehicle", None):
            raise flag_error("--preset", "calibrated cannot be combined with --vehicle")
        from mountopt.vehicle.presets import paper_2025_calibrated
        vehicle, label = paper_2025_calibrated(), "Preset: paper_2025_calibrated"
    else:
        vehicle, label = _vehicle(args), ""
    reproduce(args.out, vehicle=vehicle, n_elements=args.n_elements, jit=bool(args.jit),
              label=label)
    return 0


def _cmd_frf(args: argparse.Namespace) -> int:
    from pathlib import Path

    from mountopt.physics.model import DOFS, PlanarModel
    _band("--f-min", "--f-max", args.f_min, args.f_max)
    model = PlanarModel(_vehicle(args), args.mount_model, args.n_elements, jit=bool(args.jit))
    f = np.logspace(np.log10(args.f_min), np.log10(args.f_max), args.n_freq)
    fr = model.frequency_response(f, speed=args.speed, excitation=args.excitation)
    names = list(DOFS) if args.dof == ["all"] else args.dof
    print(f"{'f [Hz]':>10}" + "".join(f"{'|' + n + '|':>13}" for n in names) + f"{'|F_T|':>13}")
    step = max(1, len(f) // args.rows)
    for i in range(0, len(f), step):
        print(f"{f[i]:>10.4g}" + "".join(f"{abs(fr[n][i]):>13.4e}" for n in names)
              + f"{fr.transmitted_force_norm[i]:>13.4e}")
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        fr.to_csv(out / f"frf_{args.excitation}.csv")
        print(f"wrote {out / f'frf_{args.excitation}.csv'}")
    return 0


def _cmd_converge(args: argparse.Namespace) -> int:
    from pathlib import Path

    from mountopt.analysis.convergence import convergence
    _band("--f-min", "--f-max", args.f_min, args.f_max)
    res = convergence(_vehicle(args), criterion=args.criterion, band=(args.f_min, args.f_max),
                      excitation=args.excitation, speed=args.speed, n_start=args.n_start,
                      growth=args.growth, n_max=args.n_max, metric=args.metric,
                      stop=not args.all)
    print(res.table())
    if args.out:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        ax = res.plot()
        ax.figure.savefig(out / "convergence.png", dpi=120)
        plt.close(ax.figure)
        print(f"wrote {out / 'convergence.png'}")
        from mountopt.io.archive import save_table
        print(f"wrote {save_table(res.to_frame(), out / 'convergence.csv')}")
    return 0


def _cmd_modes(args: argparse.Namespace) -> int:
    from pathlib import Path

    from mountopt.modes.solver import modes
    res = modes(_vehicle(args), n_elements=args.n_elements, mount_model=args.mount_model,
                f_max=args.f_max)
    print(res.table())
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "modes.txt").write_text(res.table() + "\n")
        print(f"wrote {out / 'modes.txt'}")
        from mountopt.io.archive import save_table
        print(f"wrote {save_table(res.to_frame(), out / 'modes.csv')}")
    return 0


def _cmd_optimize(args: argparse.Namespace) -> int:
    from mountopt.studies.runner import run_problem
    argv = list(args.problem_args)
    if args.vehicle:
        argv += ["--vehicle", args.vehicle]
    if args.out:
        argv += ["--out", args.out]
    if args.jit:
        argv += ["--jit"]
    return run_problem(args.problem, argv)


def _cmd_robust_check(args: argparse.Namespace) -> int:
    from mountopt.io.archive import load_result
    from mountopt.studies.robust import parse_distribution, robust_check, scenario_distributions
    saved = load_result(args.result)
    if saved.problem is None:
        raise ValueError(f"{args.result}: the archive holds no readable problem "
                         f"({saved.problem_reason}).")
    dists = dict(parse_distribution(d) for d in args.dist) or scenario_distributions(
        saved.problem)
    if not dists:
        raise ValueError("the problem has no scenarios to sample from; give --dist.")
    chk = robust_check(saved, dists, n=args.samples, seed=args.seed,
                       executor="serial" if args.workers == 1 else args.workers)
    print(f"robust check of {args.result}: " + ", ".join(
        f"{k} ~ {d.kind}({d.a:g}, {d.b:g}{'' if d.relative else ', absolute'})"
        for k, d in dists.items()))
    print(chk.table())
    out = _out(args)
    if out is not None:
        import matplotlib.pyplot as plt
        fig = chk.plot()
        fig.savefig(out / "robust_check.png", dpi=120)
        plt.close(fig)
        print(f"wrote {out / 'robust_check.png'}")
    return 0


def _save_plot(ax, path) -> None:
    import matplotlib.pyplot as plt
    fig = ax.figure
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"wrote {path}")


def _out(args: argparse.Namespace):
    from pathlib import Path
    if not args.out:
        return None
    import matplotlib
    matplotlib.use("Agg")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    return out


def _cmd_optimum_sensitivity(args: argparse.Namespace) -> int:
    from mountopt.design.optimum import optimum_sensitivity
    from mountopt.design.solve import solve
    problem, kw = _problem(args)
    kw = _solve_options(args, kw)
    kw.setdefault("quiet", True)
    result = solve(problem, **kw)
    print(f"{problem.name}: {result.status}, J* = {result.fun:.6g}, {result.nit} iterations")
    if not result.success:
        print(result.message)
        return 1
    res = optimum_sensitivity(result, args.params)
    print(res.table(args.rows))
    if args.fd_check:
        top = [n for n in res.names[:args.rows] if not (n.endswith(".f_min")
                                                        or n.endswith(".f_max"))][:3]
        print(res.check_resolve(top).table())
    out = _out(args)
    if out is not None:
        res.to_frame().to_csv(out / "optimum_sensitivity.csv")
        print(f"wrote {out / 'optimum_sensitivity.csv'}")
        _save_plot(res.plot(n=min(args.rows, 20)), out / "optimum_sensitivity.png")
    return 0


def _cmd_sensitivity(args: argparse.Namespace) -> int:
    from mountopt.analysis.sensitivity import elasticities
    from mountopt.physics.model import PlanarModel
    if args.problem:
        return _cmd_optimum_sensitivity(args)
    model = PlanarModel(_vehicle(args), args.mount_model, args.n_elements, jit=bool(args.jit))
    metric = _metrics([args.metric], args)[args.metric]     # the sweep's metrics, one family
    res = elasticities(model, metric, params=args.params)
    print(res.table(args.rows))
    if args.fd_check:
        err = res.check_fd(n=args.rows)
        print(f"finite-difference check of the top {args.rows}: max relative discrepancy of "
              f"the elasticities {err:.2e} ({'OK' if err < 1e-4 else 'LARGE'})")
    out = _out(args)
    if out is not None:
        res.to_frame().to_csv(out / f"sensitivity_{args.metric}.csv", index=False)
        print(f"wrote {out / f'sensitivity_{args.metric}.csv'}")
        _save_plot(res.plot(n=min(args.rows, 20)), out / f"tornado_{args.metric}.png")
    return 0


def _axis(text: str) -> tuple[str, np.ndarray]:
    """NAME=START:STOP:N[:log] or NAME=v1,v2,... (SI values)."""
    if "=" not in text:
        raise ValueError(f"--axis {text!r}: write NAME=START:STOP:N[:log] or NAME=v1,v2,...")
    name, spec = text.split("=", 1)
    try:
        if ":" in spec:
            parts = spec.split(":")
            if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] not in ("log", "lin")):
                raise ValueError
            a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
            if n < 1:
                raise ValueError
            log = len(parts) == 4 and parts[3] == "log"
            return name, np.geomspace(a, b, n) if log else np.linspace(a, b, n)
        return name, np.array([float(v) for v in spec.split(",")])
    except ValueError:
        raise ValueError(f"--axis {text!r}: write NAME=START:STOP:N[:log] (N >= 1) or "
                         "NAME=v1,v2,... with numbers in SI units") from None


def _problem(args: argparse.Namespace):
    """(DesignProblem, solve options) from a problem name of problems/ or a problem file."""
    from mountopt.studies.runner import find_problem_file, is_problem_file, load_problem
    name = args.problem
    if is_problem_file(name):
        import dataclasses

        from mountopt.io.problem_file import load_problem_file
        spec = load_problem_file(find_problem_file(name))
        problem = spec.problem
        if args.vehicle:
            problem = dataclasses.replace(problem, vehicle=_vehicle(args))
        return problem, dict(spec.solve_options)
    mod = load_problem(name)
    return mod.make_problem(_vehicle(args), n_elements=args.n_elements,
                            n_frequencies=args.n_frequencies), {}


def _executor(text: str):
    return int(text) if text.isdigit() else text


def _solve_options(args: argparse.Namespace, base: dict) -> dict:
    from mountopt.design.compiled import default_jit
    kw = dict(base)
    if args.jit is not None or "jit" not in kw:
        kw["jit"] = default_jit(args.jit)
    if args.max_iter is not None:
        kw["options"] = dict(kw.get("options") or {}, max_iter=args.max_iter)
    return kw


def _cmd_sweep(args: argparse.Namespace) -> int:
    from mountopt.studies.sweep import Evaluate, sweep
    axes = dict(_axis(a) for a in args.axis)
    if len(axes) != len(args.axis):
        raise ValueError("--axis: each name once")
    if args.problem:
        target, kw = _problem(args)
        kw = _solve_options(args, kw)
    else:
        target, kw = Evaluate(_vehicle(args), _metrics(args.metric, args),
                              mount_model=args.mount_model, n_elements=args.n_elements), {}
    res = sweep(target, axes, executor=_executor(args.executor), store=args.store,
                resume=not args.no_resume, progress=not args.no_progress, **kw)
    print(res.table())
    out = _out(args)
    if out is not None:
        print(f"wrote {res.save(out / 'sweep.csv')}")
        for c in res.columns[:4]:
            _save_plot(res.plot(c), out / f"sweep_{c}.png")
    return 0 if res.success.all() else 1


def _metrics(names: Sequence[str], args: argparse.Namespace) -> dict:
    from mountopt.metrics.force import PeakForce
    from mountopt.metrics.parameters import MountMass, StaticSag
    from mountopt.metrics.ride import RideComfort
    make = {"peak_force": lambda: PeakForce(band=(args.f_min, args.f_max),
                                            n_frequencies=args.n_frequencies,
                                            excitation=args.excitation, speed=args.speed),
            "ride_comfort": lambda: RideComfort(road=args.road, speeds=args.speed,
                                                seat_x=args.seat_x),
            "static_sag": StaticSag, "mount_mass": MountMass}
    bad = [n for n in names if n not in make]
    if bad:
        raise ValueError(f"--metric {bad}: choose from {sorted(make)}")
    if "peak_force" in names:
        _band("--f-min", "--f-max", args.f_min, args.f_max)
    return {n: make[n]() for n in names}


def _cmd_pareto(args: argparse.Namespace) -> int:
    from mountopt.studies.pareto import pareto_front
    problem, kw = _problem(args)
    kw = _solve_options(args, kw)
    levels = None if args.levels is None else real_list("--levels", args.levels)
    front = pareto_front(problem, constraint=args.constraint, levels=levels,
                         n_points=args.n_points, executor=_executor(args.executor),
                         progress=not args.no_progress, **kw)
    print(front.table())
    out = _out(args)
    if out is not None:
        print(f"wrote {front.save(out)}")
        _save_plot(front.plot(), out / "pareto_front.png")
    return 0 if front.success.all() else 1


def _cmd_explore(args: argparse.Namespace) -> int:
    from mountopt.explore.server import serve
    if args.vehicle:
        _vehicle(args)                      # a bad file fails here, in one line
    return serve(args.vehicle, port=args.port, save_path=args.save)


def _cmd_fit_material(args: argparse.Namespace) -> int:
    from pathlib import Path

    from mountopt.analysis.material_fit import fit
    from mountopt.io.vehicle_file import dump_material
    T_ref = None if args.t_ref is None else args.t_ref + 273.15
    held = {} if args.c1 is None and args.c2 is None else {"C1": args.c1, "C2": args.c2}
    res = fit(args.data, law=args.law, shift=args.shift, T_ref=T_ref, starts=args.starts,
              rho=args.rho, **held)
    print(res.table().to_string(float_format=lambda x: f"{x:.6g}"))
    print(f"rms of the log residuals {res.rms:.4g}; IPOPT: {res.status}")
    for note in res.extra.get("notes", []):
        print(f"note: {note}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    name = Path(args.data).stem
    note = (f"fitted by mountopt fit-material to {Path(args.data).name}: law {args.law}, "
            f"shift {args.shift}, rms of the log residuals {res.rms:.3g}, IPOPT "
            f"{res.status}\nrho is not measured by a DMA: set it.")
    (out / f"{name}_material.toml").write_text(dump_material(res.material, note),
                                               encoding="utf-8")
    res.table().to_csv(out / f"{name}_fit_table.csv")
    res.to_frame().to_csv(out / f"{name}_fit_points.csv", index=False)
    print(f"wrote {out / (name + '_material.toml')} and the fit tables")
    if not args.no_plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        axs = res.plot()
        axs[0].figure.tight_layout()
        axs[0].figure.savefig(out / f"{name}_fit.png", dpi=120)
        plt.close(axs[0].figure)
    return 0 if res.success else 1


def build_parser() -> argparse.ArgumentParser:
    parser = ArgumentParser(
        prog="mountopt",
        description="Planar dynamics of an electric motorcycle with discretized engine "
                    "mounts, and mount design optimisation (CasADi + IPOPT).")
    sub = parser.add_subparsers(dest="command", required=True)

    def common(p: argparse.ArgumentParser, out_default: str | None = None) -> None:
        p.add_argument("--vehicle", metavar="FILE.toml",
                       help="vehicle description (default: the paper_2025 preset)")
        p.add_argument("--out", default=out_default, metavar="DIR", help="output directory")
        p.add_argument("--jit", action="store_true", default=None,
                       help="compile with gcc (studies and optimisations: the default when "
                            "gcc exists)")

    def metric_options(p: argparse.ArgumentParser) -> None:
        """The fields of the metrics of ``_metrics`` (sensitivity and sweep alike)."""
        p.add_argument("--excitation", default="powertrain_fy",
                       choices=["road", "powertrain_fx", "powertrain_fy", "powertrain_moment"])
        p.add_argument("--f-min", type=_HZ, default=1000.0, help="peak_force band start [Hz]")
        p.add_argument("--f-max", type=_HZ, default=5000.0, help="peak_force band end [Hz]")
        p.add_argument("--road", default="C", help="ride_comfort: ISO 8608 class (C)")
        p.add_argument("--speed", type=_SPEED, default=20.0, help="forward speed [m/s]")
        p.add_argument("--seat-x", type=in_range(FIELD_RANGES["Point.x"]), default=0.0,
                       help="ride_comfort: seat position from the sprung centre of mass [m]")

    p = sub.add_parser("reproduce", help="the paper's figures 3-7 as PNG + CSV, and a summary")
    common(p, "reproduce_out")
    p.add_argument("--n-elements", type=_N_ELEMENTS, default=80, help="N of chain mounts (80)")
    p.add_argument("--preset", choices=("paper", "calibrated"), default="paper",
                   help="paper_2025 (default) or paper_2025_calibrated (assumed values moved "
                        "until every testable claim of the paper holds)")
    p.set_defaults(func=_cmd_reproduce)

    from mountopt.cli.campbell import add_campbell_parser
    add_campbell_parser(sub, common)

    from mountopt.cli.transient import add_transient_parser
    add_transient_parser(sub, common)

    p = sub.add_parser("frf", help="print a frequency response table")
    common(p)
    p.add_argument("--excitation", default="road",
                   choices=["road", "powertrain_fx", "powertrain_fy", "powertrain_moment"])
    p.add_argument("--speed", type=_SPEED, default=30.0, help="forward speed [m/s]")
    p.add_argument("--mount-model", default="chain", choices=["chain", "spring", "rod"])
    p.add_argument("--n-elements", type=_N_ELEMENTS, default=80)
    p.add_argument("--f-min", type=_HZ, default=0.1, help="[Hz]")
    p.add_argument("--f-max", type=_HZ, default=5000.0, help="[Hz]")
    p.add_argument("--n-freq", type=integer(2, 10**6), default=1000)
    p.add_argument("--rows", type=integer(1), default=25, help="rows printed")
    p.add_argument("--dof", nargs="+", default=["y", "y_f", "y_r", "y_p"],
                   help="DOFs to print, or 'all'")
    p.set_defaults(func=_cmd_frf)

    p = sub.add_parser("converge", help="the paper's convergence study in N, with the rod's "
                                        "verdict on it")
    common(p)
    p.add_argument("--criterion", type=real(0.0, 1.0), default=0.05, help="relative change (0.05)")
    p.add_argument("--excitation", default="road",
                   choices=["road", "powertrain_fx", "powertrain_fy", "powertrain_moment"])
    p.add_argument("--speed", type=_SPEED, default=30.0, help="[m/s]")
    p.add_argument("--f-min", type=_HZ, default=0.1, help="band start [Hz]")
    p.add_argument("--f-max", type=_HZ, default=5000.0, help="band end [Hz]")
    p.add_argument("--metric", default="pointwise", choices=["pointwise", "peak"])
    p.add_argument("--n-start", type=integer(1, 5000), default=5)
    p.add_argument("--growth", type=real(1.0, 100.0), default=2.0)
    p.add_argument("--n-max", type=integer(1, 5000), default=640)
    p.add_argument("--all", action="store_true", help="run the whole N sequence")
    p.set_defaults(func=_cmd_converge)

    p = sub.add_parser("modes", help="natural modes with the mounts' internal DOFs")
    common(p)
    p.add_argument("--mount-model", default="chain", choices=["chain", "spring", "rod"])
    p.add_argument("--n-elements", type=_N_ELEMENTS, default=80)
    p.add_argument("--f-max", type=_HZ, default=2000.0, help="highest mode [Hz]")
    p.set_defaults(func=_cmd_modes)

    p = sub.add_parser("optimize", help="run a mount design problem with IPOPT: a name of "
                                        "problems/ (hf_force, ride_comfort, tradeoff) or a "
                                        "problem FILE.toml")
    common(p)
    p.add_argument("problem", help="problem name (hf_force, ride_comfort, tradeoff) or "
                                   "FILE.toml")
    p.add_argument("problem_args", nargs=argparse.REMAINDER,
                   help="options of the problem (see mountopt optimize NAME --help)")
    p.set_defaults(func=_cmd_optimize)

    p = sub.add_parser("robust-check", help="yield of a saved optimum under random fixed "
                                            "parameters (default: spanning its scenarios)")
    p.add_argument("result", help="RESULT.json written by 'mountopt optimize --out'")
    p.add_argument("--samples", type=integer(1, 10**7), default=1000)
    p.add_argument("--seed", type=integer(0), default=0)
    p.add_argument("--workers", type=integer(1, 1024), default=1,
                   help="worker processes (1: in this process)")
    p.add_argument("--dist", action="append", default=[], metavar="PATH=KIND:A:B[:abs]",
                   help="a distribution, e.g. 'mounts.*.material.E0=normal:1:0.05' (a factor) "
                        "or 'mounts.*.temperature=uniform:253.15:333.15:abs' [SI]")
    p.add_argument("--out", help="directory for the histograms (robust_check.png)")
    p.set_defaults(func=_cmd_robust_check)

    p = sub.add_parser("sensitivity", help="ranked elasticities d ln J / d ln p of a metric "
                                           "to every parameter (AD), tornado plot")
    common(p)
    p.add_argument("--metric", default="peak_force",
                   choices=["peak_force", "ride_comfort", "static_sag", "mount_mass"])
    p.add_argument("--mount-model", default="chain", choices=["chain", "spring", "rod"])
    p.add_argument("--n-elements", type=_N_ELEMENTS, default=80)
    metric_options(p)
    p.add_argument("--params", nargs="+", default=None, help="parameters (default all)")
    p.add_argument("--rows", type=integer(1), default=15, help="rows printed")
    p.add_argument("--fd-check", action="store_true",
                   help="check against central differences (with --problem: re-solves)")
    p.add_argument("--problem", default=None,
                   help="instead: solve this problem (name or FILE.toml) and give the "
                        "optimum's sensitivity to the fixed parameters and constraint limits")
    p.add_argument("--n-frequencies", type=integer(2, 10**6), default=500,
                   help="peak_force grid points (with --problem: of the problem's band)")
    p.add_argument("--no-jit", dest="jit", action="store_false", default=None,
                   help="--problem: interpreted CasADi (default: compiled if gcc exists)")
    p.add_argument("--max-iter", type=integer(0), default=None, help="--problem: IPOPT max_iter")
    p.set_defaults(func=_cmd_sensitivity)

    def study(p: argparse.ArgumentParser) -> None:
        p.add_argument("--executor", default="process",
                       help="serial, process (default: a pool, one worker per core) or a "
                            "worker count")
        p.add_argument("--n-elements", type=_N_ELEMENTS, default=80)
        p.add_argument("--n-frequencies", type=integer(2, 10**6), default=500,
                       help="grid points of the 1-5 kHz band (problems of problems/)")
        p.add_argument("--no-jit", dest="jit", action="store_false", default=None,
                       help="interpreted CasADi (default: compiled if gcc exists)")
        p.add_argument("--max-iter", type=integer(0), default=None, help="IPOPT max_iter")
        p.add_argument("--no-progress", action="store_true", help="no progress bar")

    p = sub.add_parser("sweep", help="sweep one or two parameters (or the speed) of metrics or "
                                     "of an optimisation")
    common(p)
    p.add_argument("--axis", action="append", required=True, metavar="NAME=SPEC",
                   help="NAME=START:STOP:N[:log] or NAME=v1,v2,... (SI); NAME a parameter "
                        "path or 'speed'; give one or two")
    p.add_argument("--metric", nargs="+", default=["peak_force", "ride_comfort"],
                   help="metrics to evaluate: peak_force ride_comfort static_sag mount_mass")
    p.add_argument("--problem", default=None,
                   help="optimise at each point instead: a problem name or FILE.toml")
    p.add_argument("--mount-model", default="chain", choices=["chain", "spring", "rod"])
    metric_options(p)
    p.add_argument("--store", default=None, metavar="FILE.jsonl",
                   help="journal written as the sweep runs; an interrupted sweep resumes")
    p.add_argument("--no-resume", action="store_true", help="overwrite the store")
    study(p)
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("pareto", help="Pareto front (ε-constraint) of a problem: ride comfort "
                                      "against peak HF force by default")
    common(p)
    p.add_argument("--problem", default="tradeoff", help="problem name or FILE.toml (tradeoff)")
    p.add_argument("--constraint", default=None, help="label of the ε-constraint")
    p.add_argument("--levels", default=None,
                   help="comma-separated limits (default: between the two anchor optima)")
    p.add_argument("--n-points", type=integer(2, 1000), default=6)
    study(p)
    p.set_defaults(func=_cmd_pareto)

    p = sub.add_parser("explore", help="serve the design explorer (sliders, live views, "
                                       "optimise from here) as a page on localhost (Voilà)")
    p.add_argument("--vehicle", default=None, help="vehicle TOML file (default the preset)")
    p.add_argument("--port", type=int, default=8866, help="port on localhost (8866)")
    p.add_argument("--save", default="explored_vehicle.toml",
                   help="file the page's 'save design' writes (explored_vehicle.toml)")
    p.set_defaults(func=_cmd_explore)

    p = sub.add_parser("fit-material", help="fit a modulus law and its WLF shift to DMA data "
                       "(CSV: frequency_hz, temperature_c, storage_pa, loss_pa)")
    p.add_argument("data", metavar="DATA.csv")
    p.add_argument("--law", default="two_fractional", choices=["two_fractional",
                                                               "fractional_zener"])
    p.add_argument("--shift", default="wlf", choices=["wlf", "none"])
    p.add_argument("--t-ref", type=real(-273.15, 700.0, "°C"), default=None,
                   help="reference temperature [°C] (default: the measured one nearest 23)")
    p.add_argument("--c1", type=in_range(FIELD_RANGES["Material.C1"]), default=None,
                   help="hold C1 [-] (with --c2)")
    p.add_argument("--c2", type=in_range(FIELD_RANGES["Material.C2"]), default=None,
                   help="hold C2 [K] (with --c1)")
    p.add_argument("--starts", type=integer(1, 50), default=4, help="starts of IPOPT (4)")
    p.add_argument("--rho", type=in_range(FIELD_RANGES["Material.rho"]), default=1100.0,
                   help="density of the written material [kg/m^3] (1100)")
    p.add_argument("--out", default="fit_material_out", metavar="DIR", help="output directory")
    p.add_argument("--no-plot", action="store_true", help="skip the PNG")
    p.set_defaults(func=_cmd_fit_material)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:                # a bad flag: one line already on stderr
        return exc.code if isinstance(exc.code, int) else 2
    try:
        return int(args.func(args) or 0)
    except SystemExit as exc:                # a problem script's own parser (one line, too)
        return exc.code if isinstance(exc.code, int) else 2
    except KeyboardInterrupt:
        print(f"mountopt {args.command}: interrupted", file=sys.stderr)
        return 130
    except (MountoptError, ValueError, KeyError, OSError, RuntimeError, ArithmeticError,
            TypeError, ImportError) as err:      # bad input: one line, no traceback
        text = err.args[0] if isinstance(err, KeyError) and err.args else str(err)
        line = " ".join(str(text).split()) or type(err).__name__
        print(f"mountopt {args.command}: error: {line}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
