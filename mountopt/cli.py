"""The ``mountopt`` command: ``mountopt reproduce | frf | converge | modes | optimize``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

__all__ = ["main"]


def _vehicle(args: argparse.Namespace):
    from .presets import paper_2025
    path = getattr(args, "vehicle", None)
    if path:
        from .config import load_vehicle
        return load_vehicle(path)
    return paper_2025()


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce
    reproduce(args.out, vehicle=_vehicle(args), n_elements=args.n_elements, jit=args.jit)
    return 0


def _cmd_frf(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .model import DOFS, PlanarModel
    model = PlanarModel(_vehicle(args), args.mount_model, args.n_elements, jit=args.jit)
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

    from .studies import convergence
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
    return 0


def _cmd_modes(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .modes import modes
    res = modes(_vehicle(args), n_elements=args.n_elements, mount_model=args.mount_model,
                f_max=args.f_max)
    print(res.table())
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "modes.txt").write_text(res.table() + "\n")
        print(f"wrote {out / 'modes.txt'}")
    return 0


def _cmd_optimize(args: argparse.Namespace) -> int:
    from .problem_runner import run_problem
    return run_problem(args.problem, args.problem_args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mountopt",
        description="Planar dynamics of an electric motorcycle with discretized engine "
                    "mounts, and mount design optimisation (CasADi + IPOPT).")
    sub = parser.add_subparsers(dest="command", required=True)

    def common(p: argparse.ArgumentParser, out_default: str | None = None) -> None:
        p.add_argument("--vehicle", metavar="FILE.toml",
                       help="vehicle description (default: the paper_2025 preset)")
        p.add_argument("--out", default=out_default, metavar="DIR", help="output directory")
        p.add_argument("--jit", action="store_true", help="compile the model with gcc")

    p = sub.add_parser("reproduce", help="the paper's figures 3-7 as PNG + CSV, and a summary")
    common(p, "reproduce_out")
    p.add_argument("--n-elements", type=int, default=80, help="N of chain mounts (80)")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("frf", help="print a frequency response table")
    common(p)
    p.add_argument("--excitation", default="road",
                   choices=["road", "powertrain_fx", "powertrain_fy", "powertrain_moment"])
    p.add_argument("--speed", type=float, default=30.0, help="forward speed [m/s]")
    p.add_argument("--mount-model", default="chain", choices=["chain", "spring", "rod"])
    p.add_argument("--n-elements", type=int, default=80)
    p.add_argument("--f-min", type=float, default=0.1, help="[Hz]")
    p.add_argument("--f-max", type=float, default=5000.0, help="[Hz]")
    p.add_argument("--n-freq", type=int, default=1000)
    p.add_argument("--rows", type=int, default=25, help="rows printed")
    p.add_argument("--dof", nargs="+", default=["y", "y_f", "y_r", "y_p"],
                   help="DOFs to print, or 'all'")
    p.set_defaults(func=_cmd_frf)

    p = sub.add_parser("converge", help="the paper's convergence study in N, with the rod's "
                                        "verdict on it")
    common(p)
    p.add_argument("--criterion", type=float, default=0.05, help="relative change (0.05)")
    p.add_argument("--excitation", default="road",
                   choices=["road", "powertrain_fx", "powertrain_fy", "powertrain_moment"])
    p.add_argument("--speed", type=float, default=30.0, help="[m/s]")
    p.add_argument("--f-min", type=float, default=0.1, help="band start [Hz]")
    p.add_argument("--f-max", type=float, default=5000.0, help="band end [Hz]")
    p.add_argument("--metric", default="pointwise", choices=["pointwise", "peak"])
    p.add_argument("--n-start", type=int, default=5)
    p.add_argument("--growth", type=float, default=2.0)
    p.add_argument("--n-max", type=int, default=640)
    p.add_argument("--all", action="store_true", help="run the whole N sequence")
    p.set_defaults(func=_cmd_converge)

    p = sub.add_parser("modes", help="natural modes with the mounts' internal DOFs")
    common(p)
    p.add_argument("--mount-model", default="chain", choices=["chain", "spring", "rod"])
    p.add_argument("--n-elements", type=int, default=80)
    p.add_argument("--f-max", type=float, default=2000.0, help="highest mode [Hz]")
    p.set_defaults(func=_cmd_modes)

    p = sub.add_parser("optimize", help="run a mount design problem of problems/ with IPOPT "
                                        "(hf_force, ride_comfort, tradeoff)")
    p.add_argument("problem", help="problem name: hf_force, ride_comfort or tradeoff")
    p.add_argument("problem_args", nargs=argparse.REMAINDER,
                   help="options of the problem (see mountopt optimize NAME --help)")
    p.set_defaults(func=_cmd_optimize)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, KeyError, OSError, RuntimeError) as err:   # ParameterError is a ValueError
        print(f"mountopt {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
