"""Time the mount fit and the model updating of MODEL.md section 15; print tables.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_measured.py [--quick]``

1. ``mo.material.fit_mount`` of 200 frequencies (50 Hz - 5 kHz, the rod's k_21):
   noiseless data of known parameters and the shipped SYNTHETIC compression
   and shear sets, fractional Zener with rho free, from the part's own
   material (one start) and from the data (the default three starts):
   wall and CPU time of this process (target <= 2 s; on a shared machine the
   CPU time is the wall time an idle one would see, less the C compiler's
   children), IPOPT status, worst relative error and worst error in standard
   errors against the truth.
2. ``mo.studies.update_model`` of 5 parameters (c_f, c_r and the mounts' E0,
   E_beta, rho, tied) against 4 FRFs x 400 frequencies (accelerances per unit
   powertrain force at the vertical mounts' powertrain and frame points), rod
   mounts: wall time interpreted and compiled (target <= 20 s compiled), the
   build and solve times, iterations; noiseless data of the script's
   perturbed vehicle and the shipped SYNTHETIC set.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import time
from pathlib import Path

import numpy as np

import mountopt as mo
from mountopt.design import default_jit
from mountopt.physics.measured_frf import MeasuredFRF
from mountopt.physics.uff_export import Channel
from mountopt.studies.model_update import update_model

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "make_synthetic_measurements.py"


def _script():
    spec = importlib.util.spec_from_file_location("make_synthetic_measurements", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def bench_mount_fit(syn) -> None:
    block = syn.block()
    truth = {k: v for k, v in syn.BLOCK_MATERIAL.items() if k in ("E0", "E_inf", "tau",
                                                                  "alpha", "rho")}
    f = syn.BLOCK_FREQUENCIES
    free = tuple(truth)
    far = dataclasses.replace(block, material=dataclasses.replace(
        block.material, E0=4e6, E_inf=90e6, tau=1e-6, alpha=0.3, rho=1000.0))
    cases = []
    for d in ("compression", "shear"):
        k = mo.material.mount_stiffness(block, f, direction=d)
        exact = MeasuredFRF(frequency=f, channels=(Channel(
            name="k21", quantity="stiffness", excitation="u1", values=k, unit="N/m"),))
        cases += [(f"{d}, noiseless, 1 start", exact, far, 1),
                  (f"{d}, SYNTHETIC set, 1 start", f"synthetic_block_{d}", far, 1),
                  (f"{d}, SYNTHETIC set, 3 starts", f"synthetic_block_{d}", far, 3)]
    # warm-up: the first call imports pandas, the plotting-free analysis layer and CasADi's
    # IPOPT plugin (seconds that belong to no fit)
    mo.material.fit_mount(cases[0][1], far, free=free, starts=1)
    print(f"fit_mount, {f.size} frequencies, fractional Zener + rho (target <= 2 s)")
    print(f"{'case':<34}{'wall [s]':>10}{'CPU [s]':>9}  {'status':<24}{'max |rel. error|':>18}"
          f"{'max |error|/SE':>16}")
    for name, data, start, starts in cases:
        t, c = time.perf_counter(), time.process_time()
        d = name.split(",")[0]
        fit = mo.material.fit_mount(data, start, direction=d, free=free, starts=starts)
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        tab = fit.table(truth=truth).loc[list(free)]
        rel = float(np.max(np.abs(tab["value"] / tab["true"] - 1)))
        z = float(np.max(np.abs(tab["error_in_se"])))
        print(f"{name:<34}{wall:>10.2f}{cpu:>9.2f}  {fit.status:<24}{rel:>18.2e}{z:>16.2f}")


def bench_update(syn, quick: bool) -> None:
    model = mo.PlanarModel(mo.paper_2025(), mount_model="rod")
    truth = syn.VEHICLE_TRUTH
    f = syn.VEHICLE_FREQUENCIES
    fr = model.frequency_response(f, excitation="powertrain_fy",
                                  params=model.parameters(truth))
    exact = MeasuredFRF(frequency=f, channels=tuple(
        c for c in fr.channels("acceleration", include=("mount_ends",))
        if c.name in syn.VEHICLE_CHANNELS))
    runs = [("noiseless", exact, False), ("SYNTHETIC set", "synthetic_vehicle_frf", False)]
    if not quick and default_jit(None):
        runs += [("noiseless", exact, True), ("SYNTHETIC set", "synthetic_vehicle_frf", True)]
    print(f"\nupdate_model, 5 parameters, 4 FRFs x {f.size} frequencies (target <= 20 s "
          "compiled)")
    print(f"{'data':<16}{'jit':>5}{'wall [s]':>10}{'CPU [s]':>9}{'build [s]':>11}{'solve [s]':>11}"
          f"{'nit':>5}  {'status':<26}{'max |rel. error|':>18}{'max |error|/SE':>16}")
    for name, data, jit in runs:
        t, c = time.perf_counter(), time.process_time()
        up = update_model(model, data, list(truth), jit=jit)
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        tab = up.table(truth=truth)
        rel = float(np.max(np.abs(tab["value"] / tab["true"] - 1)))
        z = float(np.nanmax(np.abs(tab["error_in_se"])))
        r = up.result
        print(f"{name:<16}{str(jit):>5}{wall:>10.2f}{cpu:>9.2f}{r.build_time:>11.2f}"
              f"{r.solve_time:>11.2f}"
              f"{r.nit:>5}  {r.status:<26}{rel:>18.2e}{z:>16.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="no compiled runs")
    args = ap.parse_args()
    syn = _script()
    bench_mount_fit(syn)
    bench_update(syn, args.quick)


if __name__ == "__main__":
    main()
