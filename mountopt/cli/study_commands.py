"""The study subcommands of ``mountopt``: ``sensitivity`` (of a metric or of an optimum),
``sweep`` and ``pareto``."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

import numpy as np

from mountopt.cli.arguments import in_range, integer, real_list
from mountopt.cli.common import (
    HZ,
    N_ELEMENTS,
    SPEED,
    add_common,
    add_mount_model,
    check_band,
    out_dir,
    save_plot,
    vehicle_from_args,
)
from mountopt.metrics.base import DESIGN_SPEED
from mountopt.metrics.receiver import RECEIVER_DIRECTIONS, RECEIVER_QUANTITIES
from mountopt.physics.elements import MOUNT_MODELS
from mountopt.physics.iso5349 import HAND_ARM_WEIGHTINGS
from mountopt.physics.model import EXCITATIONS
from mountopt.vehicle.validation import FIELD_RANGES

__all__ = ["add_studies_parsers"]

STUDY_METRICS = ("peak_force", "ride_comfort", "static_sag", "mount_mass", "receiver",
                 "order_receiver")
"""The metrics of ``sensitivity --metric`` and ``sweep --metric`` (:func:`metrics_from_args`):
``receiver`` is a receiver point's band peak (:class:`~mountopt.metrics.receiver.ReceiverResponse`
over ``--f-min``..``--f-max``), ``order_receiver`` its worst level along the vehicle's motor
orders over 1000-6000 rpm (:class:`~mountopt.metrics.receiver.OrderReceiver`)."""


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
    out = out_dir(args)
    if out is not None:
        res.to_frame().to_csv(out / "optimum_sensitivity.csv")
        print(f"wrote {out / 'optimum_sensitivity.csv'}")
        save_plot(res.plot(n=min(args.rows, 20)), out / "optimum_sensitivity.png")
    return 0


def _cmd_sensitivity(args: argparse.Namespace) -> int:
    from mountopt.analysis.sensitivity import elasticities
    from mountopt.physics.model import PlanarModel
    if args.problem:
        return _cmd_optimum_sensitivity(args)
    model = PlanarModel(vehicle_from_args(args), args.mount_model, args.n_elements,
                        jit=bool(args.jit))
    metric = metrics_from_args([args.metric], args)[args.metric]   # the sweep's, one family
    res = elasticities(model, metric, params=args.params)
    print(res.table(args.rows))
    if args.fd_check:
        err = res.check_fd(n=args.rows)
        print(f"finite-difference check of the top {args.rows}: max relative discrepancy of "
              f"the elasticities {err:.2e} ({'OK' if err < 1e-4 else 'LARGE'})")
    out = out_dir(args)
    if out is not None:
        res.to_frame().to_csv(out / f"sensitivity_{args.metric}.csv", index=False)
        print(f"wrote {out / f'sensitivity_{args.metric}.csv'}")
        save_plot(res.plot(n=min(args.rows, 20)), out / f"tornado_{args.metric}.png")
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
    from mountopt.cli.problem_runner import problem_module
    from mountopt.io.problem_file import find_problem_file, is_problem_file
    name = args.problem
    if is_problem_file(name):
        import dataclasses

        from mountopt.io.problem_file import load_problem_file
        spec = load_problem_file(find_problem_file(name))
        problem = spec.problem
        if args.vehicle or getattr(args, "preset", None) not in (None, "paper"):
            problem = dataclasses.replace(problem, vehicle=vehicle_from_args(args))
        return problem, dict(spec.solve_options)
    mod = problem_module(name)
    return mod.make_problem(vehicle_from_args(args), n_elements=args.n_elements,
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
    from mountopt.studies.sweep import sweep
    from mountopt.studies.sweep_targets import Evaluate
    axes = dict(_axis(a) for a in args.axis)
    if len(axes) != len(args.axis):
        raise ValueError("--axis: each name once")
    if args.problem:
        target, kw = _problem(args)
        kw = _solve_options(args, kw)
    else:
        target, kw = Evaluate(vehicle_from_args(args), metrics_from_args(args.metric, args),
                              mount_model=args.mount_model, n_elements=args.n_elements), {}
    res = sweep(target, axes, executor=_executor(args.executor), store=args.store,
                resume=not args.no_resume, progress=not args.no_progress, **kw)
    print(res.table())
    out = out_dir(args)
    if out is not None:
        print(f"wrote {res.save(out / 'sweep.csv')}")
        for c in res.columns[:4]:
            save_plot(res.plot(c), out / f"sweep_{c}.png")
    return 0 if res.success.all() else 1


def metrics_from_args(names: Sequence[str], args: argparse.Namespace) -> dict:
    from mountopt.metrics.closed_form import MountMass, StaticSag
    from mountopt.metrics.force import PeakForce
    from mountopt.metrics.receiver import OrderReceiver, ReceiverResponse
    from mountopt.metrics.ride import RideComfort
    weighting = None if args.weighting == "none" else args.weighting
    receiver = dict(point=args.point, quantity=args.quantity, direction=args.direction,
                    weighting=weighting)
    make = {"peak_force": lambda: PeakForce(band=(args.f_min, args.f_max),
                                            n_frequencies=args.n_frequencies,
                                            excitation=args.excitation, speed=args.speed),
            "ride_comfort": lambda: RideComfort(road=args.road, speeds=args.speed,
                                                seat_x=args.seat_x),
            "static_sag": StaticSag, "mount_mass": MountMass,
            "receiver": lambda: ReceiverResponse(band=(args.f_min, args.f_max),
                                                 n_frequencies=args.n_frequencies,
                                                 excitation=args.excitation,
                                                 speed=args.speed, **receiver),
            "order_receiver": lambda: OrderReceiver(rpm=(1000.0, 6000.0), **receiver)}
    bad = [n for n in names if n not in make]
    if bad:
        raise ValueError(f"--metric {bad}: choose from {sorted(make)}")
    if "peak_force" in names or "receiver" in names:
        check_band("--f-min", "--f-max", args.f_min, args.f_max)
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
    out = out_dir(args)
    if out is not None:
        print(f"wrote {front.save(out)}")
        save_plot(front.plot(), out / "pareto_front.png")
    return 0 if front.success.all() else 1


def metric_options(p: argparse.ArgumentParser) -> None:
    """The fields of the metrics of ``metrics_from_args`` (sensitivity and sweep alike)."""
    p.add_argument("--excitation", default="powertrain_fy", choices=EXCITATIONS)
    p.add_argument("--f-min", type=HZ, default=1000.0,
                   help="peak_force and receiver band start [Hz]")
    p.add_argument("--f-max", type=HZ, default=5000.0,
                   help="peak_force and receiver band end [Hz]")
    p.add_argument("--road", default="C", help="ride_comfort: ISO 8608 class (C)")
    p.add_argument("--speed", type=SPEED, default=DESIGN_SPEED, help="forward speed [m/s]")
    p.add_argument("--seat-x", type=in_range(FIELD_RANGES["Point.x"]), default=0.0,
                   help="ride_comfort: seat position from the sprung centre of mass [m]")
    p.add_argument("--point", default="handlebar",
                   help="receiver, order_receiver: a receiver point of the vehicle "
                        "(handlebar, footpeg, seat or one of its [[receivers]])")
    p.add_argument("--quantity", default="acceleration", choices=RECEIVER_QUANTITIES,
                   help="receiver, order_receiver: the response")
    p.add_argument("--direction", default="y", choices=RECEIVER_DIRECTIONS,
                   help="receiver, order_receiver: the axis (both: the magnitude of x and y)")
    p.add_argument("--weighting", default="none", choices=("none", *HAND_ARM_WEIGHTINGS),
                   help="receiver, order_receiver: none or the ISO 5349-1 hand-arm W_h")


def study(p: argparse.ArgumentParser, executor: str = "process") -> None:
    """The options of a study of many solves (``executor``: the default of ``--executor``)."""
    p.add_argument("--executor", default=executor,
                   help="serial, process (a pool, one worker per core) or a worker count "
                        f"(default: {executor})")
    p.add_argument("--n-elements", type=N_ELEMENTS, default=80)
    p.add_argument("--n-frequencies", type=integer(2, 10**6), default=500,
                   help="grid points of the 1-5 kHz band (problems of problems/)")
    p.add_argument("--no-jit", dest="jit", action="store_false", default=None,
                   help="interpreted CasADi (default: compiled if gcc exists)")
    p.add_argument("--max-iter", type=integer(0), default=None, help="IPOPT max_iter")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def add_studies_parsers(sub: Any) -> None:
    """Add ``sensitivity``, ``sweep`` and ``pareto`` to the subparsers ``sub``."""
    p = sub.add_parser("sensitivity", help="ranked elasticities d ln J / d ln p of a metric "
                                           "to every parameter (AD), tornado plot")
    add_common(p)
    p.add_argument("--metric", default="peak_force", choices=STUDY_METRICS)
    add_mount_model(p, "chain")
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

    p = sub.add_parser("sweep", help="sweep one or two parameters (or the speed) of metrics or "
                                     "of an optimisation")
    add_common(p)
    p.add_argument("--axis", action="append", required=True, metavar="NAME=SPEC",
                   help="NAME=START:STOP:N[:log] or NAME=v1,v2,... (SI); NAME a parameter "
                        "path or 'speed'; give one or two")
    p.add_argument("--metric", nargs="+", default=["peak_force", "ride_comfort"],
                   help=f"metrics to evaluate: {' '.join(STUDY_METRICS)}")
    p.add_argument("--problem", default=None,
                   help="optimise at each point instead: a problem name or FILE.toml")
    p.add_argument("--mount-model", default="chain", choices=MOUNT_MODELS)
    metric_options(p)
    p.add_argument("--store", default=None, metavar="FILE.jsonl",
                   help="journal written as the sweep runs; an interrupted sweep resumes")
    p.add_argument("--no-resume", action="store_true", help="overwrite the store")
    study(p)
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("pareto", help="Pareto front (ε-constraint) of a problem: ride comfort "
                                      "against peak HF force by default")
    add_common(p)
    p.add_argument("--problem", default="tradeoff", help="problem name or FILE.toml (tradeoff)")
    p.add_argument("--constraint", default=None, help="label of the ε-constraint")
    p.add_argument("--levels", default=None,
                   help="comma-separated limits (default: between the two anchor optima)")
    p.add_argument("--n-points", type=integer(2, 1000), default=6)
    # serial by default: the front is two warm-started chains after two anchors, and a pool
    # of two spawned workers pays an interpreter, the imports and the NLP build per worker
    # and per phase (tradeoff, 6 points, load 4.6: 68 s wall / 28 s CPU pooled against
    # 31 s / 17 s serial)
    study(p, executor="serial")
    p.set_defaults(func=_cmd_pareto)
