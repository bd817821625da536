"""Mutation check: does the suite notice a wrong number? (issue 28; not in CI, too slow)

Each entry of :data:`MUTATIONS` is a one-line error a hand could make in the
physics, the metrics, the design layer, the studies or the presets: a file, the
exact original text (which must occur exactly once in that file, so the list
cannot silently rot when the code moves), its replacement, and the test node
ids that should notice it. For each mutation the script

1. copies the repository's working tree (without .git, virtual environments and
   caches) to a temporary directory, so the real tree is never touched;
2. applies the one replacement in the copy;
3. runs the named tests inside the copy, in a fresh interpreter whose
   ``sys.path`` starts with the copy (``PYTHONPATH``, the copy as working
   directory), after asserting in that same interpreter that ``mountopt`` is
   imported from the copy;
4. reports *caught* (a named test fails) or *survived* (all pass).

A survivor that cannot change any user-visible number carries its argument in
the list (``argument``); the target is every other mutation caught.

Before the mutations, the named tests run once on the unmutated copy (the
baseline): a test that fails anyway would make every mutation look caught.

Usage (from the repository root, in the project's virtual environment)::

    python scripts/mutation_check.py --list
    python scripts/mutation_check.py --jobs 2
    python scripts/mutation_check.py --only M07 --only M12
    python scripts/mutation_check.py --jobs 2 --markdown   # the table for the note, uncut
    python scripts/mutation_check.py --check     # every original matches once; no test run

Run it before a stop that touches those layers and paste the table in the note.
Keep ``--jobs`` at 1 or 2 on a shared machine.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_IGNORE = shutil.ignore_patterns(".git", ".venv", "venv", "__pycache__", "*.egg-info",
                                 ".pytest_cache", ".ruff_cache", "out", "results", "build",
                                 "dist", "*.pyc")
TIMEOUT = 900.0
"""Seconds one mutation's tests may take before the run is called a timeout."""


@dataclass(frozen=True)
class Mutation:
    """One one-line error: ``original`` replaced by ``replacement`` in ``file``.

    Attributes
    ----------
    id : str
        Short name, e.g. ``"M07"``.
    file : str
        Path from the repository root.
    original, replacement : str
        The exact text (must occur once in ``file``) and what it becomes.
    tests : tuple of str
        Pytest node ids (from the repository root) that should fail.
    description : str
        What a user would get.
    argument : str or None
        For a mutation allowed to survive: why it cannot change any
        user-visible number.
    """

    id: str
    file: str
    original: str
    replacement: str
    tests: tuple[str, ...]
    description: str
    argument: str | None = None


def M(id: str, file: str, original: str, replacement: str, tests: str | tuple[str, ...],
      description: str, argument: str | None = None) -> Mutation:
    return Mutation(id, file, original, replacement,
                    (tests,) if isinstance(tests, str) else tuple(tests), description, argument)


# ----------------------------------------------------------------------------- the list
# Test modules (tests/<subpackage>/ mirrors the package).
MAT = "tests/physics/test_modulus_laws.py::"
ORD = "tests/physics/test_order_run_up.py::"
TRA = "tests/physics/test_road_transient.py::"
ELE = "tests/physics/test_elements.py::"
MOD = "tests/physics/test_model.py::"
STA = "tests/physics/test_statics.py::"
COM = "tests/metrics/test_comfort.py::"
ROA = "tests/physics/test_iso8608.py::"
ROB = "tests/design/test_robust_solve.py::"
SOL = "tests/design/test_solve.py::"
CLA = "tests/studies/test_claims.py::"
CAL = "tests/studies/test_calibration.py::"
FIT = "tests/analysis/test_material_fit.py::"
MSY = "tests/modal/test_mount_system.py::"
BLK = "tests/physics/test_bonded_block.py::"
DEC = "tests/metrics/test_decoupling.py::"

_ORACLE_ORDER = ORD + "test_each_order_is_the_frequency_response_times_the_amplitudes_oracle"
_SEAT = TRA + "test_seat_acceleration_and_shock_metrics_against_the_oracle"
_RAMP = TRA + "test_ramp_ends_raised_with_zero_deflection"
_TEMP_TABLE = ("tests/studies/test_temperature.py::"
               "test_temperature_table_comfort_column_against_the_oracle")
_SCEN = ROB + "test_each_scenario_is_evaluated_at_its_own_temperature_and_part_tolerance"
_RIDE = STA + "test_ride_comfort_agrees_with_an_independent_dense_trapezoid_integral"

MUTATIONS: tuple[Mutation, ...] = (
    # ---- the twelve of issue 28 -------------------------------------------------------
    M("M01", "mountopt/physics/modulus_laws.py",
      "    return law_modulus(law, values, aT * omega)\n\n\ndef static_modulus",
      "    return law_modulus(law, values, omega / aT)\n\n\ndef static_modulus",
      MAT + "test_mount_internal_resonances_at_temperature_against_an_independent_root",
      "mount_modulus: 1/a_T for a_T (Campbell mount lines at -20 C: 991 Hz, not 3589)"),
    M("M02", "mountopt/vehicle/motor.py", "            a = term.ratio * T\n",
      "            a = term.ratio * T * load\n",
      (_ORACLE_ORDER + "[24.0-0.5]", ORD + "test_the_hand_amplitudes_are_the_package_weights"),
      "ripple moment: the load fraction applied twice (1/4 at half load)"),
    M("M03", "mountopt/physics/order_run_up.py",
      'P[pre + "on_frame.x"] * ca.sin(ang) - P[pre + "on_frame.y"] * ca.cos(ang)',
      'P[pre + "on_frame.x"] * ca.sin(ang) + P[pre + "on_frame.y"] * ca.cos(ang)',
      ORD + "test_net_moment_is_the_cross_product_of_frame_points_and_forces_oracle",
      "net moment arm: sign of the S_y cos term (6.5 % on a vehicle with S_y != 0)"),
    M("M04", "mountopt/physics/time_response.py",
      "        return iso2631.mtvv(self.weighted_seat_acceleration, self.dt)",
      "        return iso2631.mtvv(self.weighted_seat_acceleration, self.dt, 0.5)", _SEAT,
      "TimeResponse.mtvv with a 0.5 s window (4.63 for 3.28 m/s^2)"),
    M("M05", "mountopt/physics/road_transient.py",
      "    acc = -(2 * np.pi * f) ** 2 * (X[0] + seat_x * X[1])",
      "    acc = -(2 * np.pi * f) ** 2 * (X[0] - seat_x * X[1])", _SEAT,
      "seat acceleration: sign of seat_x*theta (VDV 9.42 for 8.30 at --seat-x 0.4)"),
    M("M06", "mountopt/physics/road_transient.py",
      "        y = y + np.outer(np.asarray(static, dtype=float) * final_height, record.time / T)",
      "        y = y + np.outer(np.asarray(static, dtype=float) * final_height, "
      "record.time / (2 * T))", _RAMP,
      "ramp: secular term t/(2T) (a 100 mm kerb ends at 50 mm)"),
    M("M07", "mountopt/design/scenarios.py",
      "        values[TEMPERATURE_PATH] = scenario.temperature",
      "        pass", (_SCEN, ROB + "test_mode_bounds_hold_in_every_scenario"),
      "Scenario.temperature not applied (a -20..60 C robust design is nominal-only)"),
    M("M08", "mountopt/design/robust_nlp.py",
      "        return (v - var.lower) / (var.upper - var.lower)",
      "        return z", _SCEN,
      "part tolerance ignored on a linearly scaled design variable (h x 1.2: sag 3.55 mm)"),
    M("M09", "mountopt/studies/claims.py", "HALF_OCTAVE = math.sqrt(2.0)", "HALF_OCTAVE = 2.0",
      CLA + "test_hop_band_on_both_sides_of_half_an_octave",
      "claims: the hop band widened to an octave (a 25 Hz hop 'holds')"),
    M("M10", "mountopt/studies/claims.py",
      "    ok = min(r_pk) > 1.0 and min(r_bw) > 1.0",
      "    ok = min(r_pk) > 1.0 or min(r_bw) > 1.0",
      CLA + "test_average_above_good_needs_both_the_peak_and_the_bandwidth",
      "claims: average_above_good holds on the bandwidth alone (and -> or)"),
    M("M11", "mountopt/analysis/material/material_fit.py",
      "    s2 = float(rv @ rv) / max(n - p, 1)",
      "    s2 = 2 * float(rv @ rv) / max(n - p, 1)",
      FIT + "test_noisy_fits_cover_the_truth_as_their_standard_errors_say",
      "material fit: s^2 doubled (standard errors 41 % too large)"),
    M("M12", "mountopt/studies/temperature.py",
      '    ride = RideComfort(road="C", speeds=DESIGN_SPEED)',
      '    ride = RideComfort(road="B", speeds=DESIGN_SPEED)', _TEMP_TABLE,
      "temperature table: a_w on road class B, not C (3.03 -> 1.51)"),
    # ---- physics ------------------------------------------------------------------------
    M("M13", "mountopt/physics/modulus_laws.py",
      "    im = E_alpha * ra * lib.sin(alpha * _HALF_PI) + E_beta * rb * lib.sin(beta * _HALF_PI)",
      "    im = E_alpha * ra * lib.sin(alpha * _HALF_PI) + E_beta * rb * lib.cos(beta * _HALF_PI)",
      MAT + "test_model_at_T_is_model_with_shifted_tau_against_oracle",
      "two-fractional law: cos for sin in the loss modulus of the beta element"),
    M("M14", "mountopt/physics/modulus_laws.py", "    den = 1.0 + 2.0 * r * c + r * r",
      "    den = 1.0 + r * c + r * r", MAT + "test_zener_limits_and_oracle",
      "fractional Zener: |1 + z|^2 without the factor 2 of the cross term"),
    M("M15", "mountopt/physics/modulus_laws.py", "    return lib.exp(-_LN10 * C1 * dT / (C2 + dT))",
      "    return lib.exp(-_LN10 * C1 * dT / (C2 - dT))", MAT + "test_wlf_hand_values",
      "WLF shift: C2 - dT in the denominator"),
    M("M16", "mountopt/physics/topology.py",
      "        return law_modulus(self.law_name, values, self.shift * omega)",
      "        return law_modulus(self.law_name, values, omega / self.shift)",
      MAT + "test_model_at_T_is_model_with_shifted_tau_against_oracle",
      "the elements' modulus at temperature: 1/a_T for a_T"),
    M("M17", "mountopt/physics/topology.py", "        return self.rho * self.A * self.h",
      "        return self.rho * self.A", STA + "test_mount_mass_and_parameter_combination",
      "mount mass rho*A without h"),
    M("M18", "mountopt/physics/topology.py",
      '                     A=math.pi / 4 * D * D, h=h, rho=P[pre + "material.rho"],',
      '                     A=math.pi / 2 * D * D, h=h, rho=P[pre + "material.rho"],',
      STA + "test_preset_sag_is_weight_over_vertical_stiffness",
      "mount cross-section pi D^2/2 (twice the stiffness)"),
    M("M19", "mountopt/physics/elements.py", "    m_bar = rho * A * h / N\n",
      "    m_bar = rho * A * h / (N + 1)\n", ELE + "test_inertia_sum_is_exact",
      "chain: the mount mass shared over N + 1 masses (mass lost)"),
    M("M20", "mountopt/physics/elements.py",
      "        return spring_2x2(A, h, E)\n    k = cc.scale((N + 1) * A / h, E)",
      "        return spring_2x2(A, h, E)\n    k = cc.scale(N * A / h, E)",
      ELE + "test_static_limit_all_models", "chain: element stiffness N*A*E/h for (N + 1)"),
    M("M21", "mountopt/physics/elements.py",
      "    u = cc.sqrt(cc.scale(-(omega * h) ** 2 * rho, cc.inv(E)))",
      "    u = cc.sqrt(cc.scale(-(omega * h) ** 2 * rho * 2, cc.inv(E)))",
      ELE + "test_chain_converges_to_rod_at_the_predicted_rate",
      "rod: wavenumber with twice the density"),
    M("M22", "mountopt/physics/statics.py", "GRAVITY = 9.80665", "GRAVITY = 9.81",
      STA + "test_static_sag_matches_the_statically_determinate_hand_calculation",
      "standard gravity rounded to 9.81 (sag 0.03 % off)"),
    M("M23", "mountopt/physics/statics.py",
      '    return _solve3(K, (0.0, -P["m_p"] * gravity, 0.0))',
      '    return _solve3(K, (0.0, -P["m"] * gravity, 0.0))',
      STA + "test_static_sag_matches_the_statically_determinate_hand_calculation",
      "static sag under the sprung mass's weight instead of the powertrain's"),
    M("M24", "mountopt/modal/mount_system.py",
      "        return np.sqrt(np.maximum(scipy.linalg.eigh(K, M, eigvals_only=True), 0.0))"
      " / (2 * np.pi)",
      "        return np.sqrt(np.maximum(scipy.linalg.eigh(K, M, eigvals_only=True), 0.0))"
      " / np.pi",
      STA + "test_mode_frequencies_match_numpy_eig_of_a_hand_assembled_problem",
      "mount-system modes: omega/pi for omega/(2 pi)"),
    M("M25", "mountopt/design/mode_window.py", "    w2 = (2.0 * math.pi * f_bound) ** 2",
      "    w2 = (math.pi * f_bound) ** 2",
      STA + "test_mode_bound_formulations_switch_exactly_at_the_mode_frequency",
      "mode bound matrix: the bound's omega without the 2"),
    M("M26", "mountopt/physics/iso2631.py",
      '    "Wk": dict(f1=0.4, f2=100.0, f3=12.5, f4=12.5, Q4=0.63,',
      '    "Wk": dict(f1=0.4, f2=100.0, f3=12.5, f4=12.5, Q4=0.71,',
      COM + "test_weighting_against_iso_2631_table_3", "Wk: Q4 = 0.71 for 0.63"),
    M("M27", "mountopt/physics/iso2631.py",
      "    h_h = 1.0 / (1.0 + math.sqrt(2.0) * w1 / p + (w1 / p) ** 2)",
      "    h_h = 1.0 / (1.0 + math.sqrt(3.0) * w1 / p + (w1 / p) ** 2)",
      COM + "test_weighting_against_iso_2631_table_3", "weighting high pass: sqrt 3 damping"),
    M("M28", "mountopt/physics/iso2631.py", "    return _trapezoid(x**4, dt) ** 0.25",
      "    return _trapezoid(x**4, dt) ** 0.5", TRA + "test_shock_metrics_of_hand_signals",
      "VDV: square root of the fourth-power integral"),
    M("M29", "mountopt/physics/iso2631.py",
      "    ms = _trapezoid(x**2, dt) / (dt * (x.size - 1))",
      "    ms = _trapezoid(x**2, dt) / (x.size - 1)", TRA + "test_shock_metrics_of_hand_signals",
      "crest factor: mean square without dt"),
    M("M30", "mountopt/physics/road_events.py",
      "        return (self.amplitude * np.pi * _sinc((a - w) * tau / 2) * "
      "np.exp(-0.5j * w * tau)",
      "        return (self.amplitude * np.pi * _sinc((a - w) * tau / 2) * "
      "np.exp(-1j * w * tau)", _SEAT, "half-sine spectrum: delay tau for tau/2"),
    M("M31", "mountopt/physics/road_events.py", "        return out / (1j * w)",
      "        return out / (-1j * w)",
      TRA + "test_piecewise_linear_spectrum_of_a_ramp_equals_the_ramp",
      "measured profile: Z = Zdot/(-i omega)"),
    M("M32", "mountopt/physics/road_transient.py",
      "    return (2.0 / duration) * ((np.cos(ph) - shift) @ np.ravel(zh_re)",
      "    return (1.0 / duration) * ((np.cos(ph) - shift) @ np.ravel(zh_re)",
      TRA + "test_excursion_value_and_gradient_against_oracle_fd",
      "time samples (optimiser's transient): 1/T for 2/T"),
    M("M33", "mountopt/physics/road_transient.py",
      "    y = np.fft.irfft(c, n, axis=1) * (n / T)",
      "    y = np.fft.irfft(c, n, axis=1) * (n / T / 2)", _SEAT,
      "transient synthesis: half the amplitude"),
    M("M34", "mountopt/physics/order_run_up.py", "                re[:, has_im] -= yi[:, cols]",
      "                re[:, has_im] += yi[:, cols]",
      ORD + "test_channels_of_one_order_add_coherently_by_hand",
      "complex order amplitude: sign of Y_im(a_im) in the real part"),
    M("M35", "mountopt/physics/order_run_up.py", "            f_cols.append(k * n / 60.0)",
      "            f_cols.append(k * n / 30.0)", _ORACLE_ORDER,
      "order frequency k*n/30 for k*n/60"),
    M("M36", "mountopt/physics/mount_resonances.py",
      "        phase = (w * h * np.sqrt(rho / (np.asarray(re) + 1j * np.asarray(im)))).real"
      " / np.pi",
      "        phase = (w * h * np.sqrt(rho / (np.asarray(re) + 1j * np.asarray(im)))).real"
      " / (2 * np.pi)",
      MAT + "test_mount_internal_resonances_at_temperature_against_an_independent_root",
      "internal resonances: kappa*h = 2 pi j for pi j (an octave high)"),
    # ---- vehicle: motor -------------------------------------------------------------------
    M("M37", "mountopt/vehicle/motor.py", "            re[1], im[1] = re[1] + s * a, im[1] - c * a",
      "            re[1], im[1] = re[1] + s * a, im[1] + c * a",
      ORD + "test_the_hand_amplitudes_are_the_package_weights",
      "unbalance: the force turning the other way (+i for -i)"),
    M("M38", "mountopt/vehicle/motor.py",
      "    return load * _fmin(T_max, P_max / rpm_to_omega(rpm))",
      "    return load * _fmin(T_max, P_max / rpm)", _ORACLE_ORDER,
      "traction curve: P/n in rpm for P/Omega"),
    M("M39", "mountopt/vehicle/motor.py",
      "        V = rpm_to_omega(n) * self.rolling_radius / self.reduction",
      "        V = rpm_to_omega(n) * self.rolling_radius * self.reduction",
      "tests/vehicle/test_motor.py::test_the_preset_motor_is_model_md_section_10",
      "speed tie V = Omega r_w i for Omega r_w / i (the run-up's road speeds)"),
    M("M40", "mountopt/vehicle/motor.py", "        return self.P_max / self.T_max / RPM",
      "        return self.P_max / self.T_max * RPM",
      "tests/vehicle/test_motor.py::test_the_preset_motor_is_model_md_section_10",
      "base speed in the wrong unit"),
    # ---- metrics --------------------------------------------------------------------------
    M("M41", "mountopt/physics/iso8608.py", '    "C": 256e-6,', '    "C": 128e-6,',
      ROA + "test_class_means_are_the_iso_8608_values", "ISO 8608 class C mean halved"),
    M("M42", "mountopt/physics/iso8608.py", "    coef = gd0 * n0 ** w * f ** (-w)",
      "    coef = gd0 * n0 * f ** (-w)", ROA + "test_temporal_psd_is_spatial_psd_over_speed",
      "temporal road PSD: n0 for n0^w"),
    M("M43", "mountopt/physics/iso8608.py", "    out = gd0 * (arr / n0) ** (-w)",
      "    out = gd0 * (arr * n0) ** (-w)", ROA + "test_inverse_square_law",
      "spatial road PSD: n*n0 for n/n0"),
    M("M44", "mountopt/metrics/ride.py",
      '        c = model.point_rows(self.seat_x)[1]',
      '        c = model.point_rows(-self.seat_x)[1]',
      _RIDE, "ride comfort (numbers): sign of the seat's pitch term"),
    M("M45", "mountopt/metrics/ride.py",
      '        c = ca.DM(ctx.model.point_rows(self.seat_x)[1][None, :])   # u_y of the seat',
      '        c = ca.DM(ctx.model.point_rows(-self.seat_x)[1][None, :])   # u_y of the seat',
      STA + "test_ride_comfort_averages_speeds_and_the_graph_equals_the_numbers",
      "ride comfort (optimiser's graph): sign of the seat's pitch term"),
    M("M46", "mountopt/metrics/comfort.py",
      "        w = w * np.abs(_weighting(weighting, f_hz)) ** 2",
      "        w = w * np.abs(_weighting(weighting, f_hz))",
      COM + "test_quarter_car_wk_weighted_rms_against_lyapunov",
      "weighted RMS: |W| for |W|^2"),
    M("M47", "mountopt/metrics/force.py",
      '        s = (ca.sum1(o["FT_re"] * o["FT_re"]) + ca.sum1(o["FT_im"] * o["FT_im"]))',
      '        s = (ca.sum1(o["FT_re"] * o["FT_re"]) - ca.sum1(o["FT_im"] * o["FT_im"]))',
      STA + "test_peak_force_graph_equals_frequency_response_and_validation",
      "peak force (graph): Re^2 - Im^2 for |F_T|^2"),
    M("M48", "mountopt/metrics/closed_form.py", "        return -(d[1] + self.point[0] * d[2])",
      "        return -(d[1] - self.point[0] * d[2])",
      STA + "test_static_sag_matches_the_statically_determinate_hand_calculation",
      "sag at a point: sign of the pitch term"),
    M("M49", "mountopt/metrics/order_force.py",
      "            return ca.mtimes(sq, ca.DM(weights[:, None] / 2.0))",
      "            return ca.mtimes(sq, ca.DM(weights[:, None]))",
      ORD + "test_order_force_quantities_and_rms",
      "order RMS: amplitude^2 for amplitude^2/2"),
    M("M50", "mountopt/metrics/transient_metrics.py",
      "        return ca.dot(ca.DM(w), a**4) ** 0.25",
      "        return ca.dot(ca.DM(w), a**4) ** 0.5",
      TRA + "test_shock_vdv_graph_equals_numeric_and_transient",
      "shock VDV (graph): power 1/2 for 1/4"),
    # ---- design -----------------------------------------------------------------------------
    M("M51", "mountopt/design/variables.py",
      "            return math.sqrt(self.lower * self.upper) * lib.exp(z)",
      "            return 0.5 * (self.lower + self.upper) * lib.exp(z)",
      SOL + "test_scalings_round_trip", "log scaling: arithmetic for geometric mean"),
    M("M52", "mountopt/design/variables.py",
      "            return self.lower + (self.upper - self.lower) * z",
      "            return self.lower + self.upper * z", SOL + "test_scalings_round_trip",
      "linear scaling: upper for upper - lower"),
    M("M53", "mountopt/design/scenarios.py", "            mult[index[n]] *= val",
      "            mult[index[n]] *= 1.0 / val", _SCEN,
      "scenario scale inverted (a part 1.2x taller becomes 1/1.2)"),
    M("M54", "mountopt/design/scenarios.py", "            shift[index[n]] += val",
      "            shift[index[n]] -= val",
      ROB + "test_a_heavier_rider_scenario_moves_the_sag_optimum_and_kkt_holds",
      "scenario add: subtracts (a heavier rider becomes lighter)"),
    M("M55", "mountopt/design/robust_nlp.py", "        return z + math.log(a)",
      "        return z - math.log(a)",
      ROB + "test_a_part_tolerance_on_a_design_field_scales_the_variable",
      "part tolerance on a log-scaled variable: 1/a for a"),
    M("M56", "mountopt/design/constraints.py",
      "        return (None if self.lower is None else self.lower * f,",
      "        return (None if self.lower is None else self.lower / f,",
      STA + "test_constraint_bounds_relative_to_the_baseline",
      "relative lower bound divided by the baseline"),
    # ---- studies --------------------------------------------------------------------------
    M("M57", "mountopt/studies/claims.py", "MIN_PROMINENCE_DB = 1.0", "MIN_PROMINENCE_DB = 0.5",
      CLA + "test_acceleration_peak_on_both_sides_of_1db_and_the_band",
      "claims: a peak needs 0.5 dB, not 1 dB"),
    M("M58", "mountopt/studies/claims.py",
      "def spring_low_peaks(d: ClaimInputs, f_max: float = 100.0, rel: float = 0.05)",
      "def spring_low_peaks(d: ClaimInputs, f_max: float = 100.0, rel: float = 0.1)",
      CLA + "test_force_claims_on_both_sides_of_5_percent", "claims: spring within 10 %"),
    M("M59", "mountopt/studies/claims.py",
      "def n80_converged(d: ClaimInputs, tol: float = 0.05) -> ClaimResult:",
      "def n80_converged(d: ClaimInputs, tol: float = 0.06) -> ClaimResult:",
      CLA + "test_force_claims_on_both_sides_of_5_percent", "claims: N = 80 within 6 %"),
    M("M60", "mountopt/studies/claims.py", "    ok = d.n_dof == 4 * d.n_elements + 8 == 328",
      "    ok = d.n_dof == 4 * d.n_elements + 8", CLA + "test_dof_count_on_both_sides",
      "claims: any N passes the 328-DOF claim"),
    M("M61", "mountopt/studies/claims.py", "        level = 0.1 * float(g.max())",
      "        level = 0.5 * float(g.max())",
      CLA + "test_average_above_good_bandwidth_ratio_by_hand",
      "claims: bandwidth above 50 % of the good road's peak, not 10 %"),
    M("M62", "mountopt/studies/claims.py",
      '        return ClaimResult(f"{dof}_highest_at_10", _v(r_min > 1.0), txt,',
      '        return ClaimResult(f"{dof}_highest_at_10", _v(r_min > 0.99), txt,',
      CLA + "test_speed_order_on_both_sides_of_equal_peaks",
      "claims: 'highest at 10 m/s' holds 1 % below the faster peaks"),
    M("M63", "mountopt/studies/claims.py",
      "    ok = all(math.isfinite(v) for v in vals) and all(b > a for a, b in zip(vals, "
      "vals[1:]))",
      "    ok = all(math.isfinite(v) for v in vals) and all(b >= a for a, b in zip(vals, "
      "vals[1:]))",
      CLA + "test_second_peak_must_rise_with_speed",
      "claims: a second peak that stays put 'moves'"),
    M("M64", "mountopt/studies/temperature.py",
      "            f_new = math.sqrt(float(re) / mt.material.rho) / (2 * mt.h)",
      "            f_new = math.sqrt(float(re) / mt.material.rho) / mt.h",
      MAT + "test_temperature_axis_of_a_sweep_and_the_table",
      "temperature table: first internal resonance an octave high"),
    M("M65", "mountopt/studies/yield_check.py",
      "    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d",
      "    h = z * math.sqrt(p * (1 - p) / n + z * z / (2 * n * n)) / d",
      ROB + "test_wilson_interval_matches_its_closed_form", "Wilson interval: z^2/(2n^2)"),
    M("M66", "mountopt/studies/reproduce.py", "BUMP_LENGTH = 1.0", "BUMP_LENGTH = 2.0",
      "tests/studies/test_reproduce.py::test_bump_transient_numbers_against_the_oracle",
      "reproduce: the bump transient on a 2 m bump"),
    # ---- presets ----------------------------------------------------------------------------
    M("M67", "mountopt/vehicle/presets.py",
      "    return Material(E0=5.5 * MPa, E_alpha=0.23 * MPa, E_beta=331 * MPa,",
      "    return Material(E0=5.0 * MPa, E_alpha=0.23 * MPa, E_beta=331 * MPa,",
      CAL + "test_values_the_paper_gives_are_untouched", "preset: E0 = 5.0 MPa"),
    M("M68", "mountopt/vehicle/presets.py",
      "                   k_pf=180 * kN_per_m, k_pr=180 * kN_per_m, c_pf=100.0, c_pr=100.0,",
      "                   k_pf=180 * kN_per_m, k_pr=180 * kN_per_m, c_pf=100.0, c_pr=120.0,",
      CAL + "test_values_the_paper_gives_are_untouched", "preset: rear tyre damping 120"),
    M("M69", "mountopt/vehicle/presets.py",
      "                   x_sa=270 * mm, y_sa=30 * mm, phi=10 * deg, k_sa=1e8, mounts=mounts,",
      "                   x_sa=270 * mm, y_sa=30 * mm, phi=-10 * deg, k_sa=1e8, mounts=mounts,",
      CAL + "test_values_the_paper_gives_are_untouched", "preset: swing arm angle -10 deg"),
    M("M70", "mountopt/vehicle/presets.py",
      '    "mounts.front_vertical.D": (0.040, 0.048, "stiffer front vertical mount (173 -> 272 '
      'kN/m) "',
      '    "mounts.front_vertical.D": (0.040, 0.050, "stiffer front vertical mount (173 -> 272 '
      'kN/m) "',
      CAL + "test_the_calibrated_values_are_the_frozen_study_result_literally",
      "calibrated preset: front vertical D 50 mm (in CALIBRATED_CHANGES and so the preset)"),
    M("M71", "mountopt/vehicle/motor.py",
      "                         MotorOrder(order=48, ratio=0.01),",
      "                         MotorOrder(order=48, ratio=0.012),",
      "tests/vehicle/test_motor.py::test_the_preset_motor_is_model_md_section_10",
      "preset motor: cogging ratio 0.012"),
    M("M72", "mountopt/vehicle/motor.py",
      "    return Motor(pole_pairs=4, slots=48, T_max=110.0, P_max=40e3, n_max=6000.0,",
      "    return Motor(pole_pairs=4, slots=48, T_max=120.0, P_max=40e3, n_max=6000.0,",
      "tests/vehicle/test_motor.py::test_the_preset_motor_is_model_md_section_10",
      "preset motor: T_max = 120 N m"),
    M("M73", "mountopt/vehicle/params.py",
      'PRESET_WLF = {"T_ref": 296.15, "C1": 6.2, "C2": 145.0}',
      'PRESET_WLF = {"T_ref": 296.15, "C1": 8.86, "C2": 145.0}',
      MAT + "test_mount_internal_resonances_at_temperature_against_an_independent_root",
      "preset WLF: C1 = 8.86 (the universal constant at T_g + 50 K, not moved to 23 C)"),
    # ---- analysis ---------------------------------------------------------------------------
    M("M74", "mountopt/analysis/material/material_fit.py", "    se = np.sqrt(np.abs(np.diag(cov)))",
      "    se = np.abs(np.diag(cov))",
      FIT + "test_noisy_fits_cover_the_truth_as_their_standard_errors_say",
      "material fit: variances reported as standard errors"),
    # ---- bonded blocks and decoupling (MODEL.md 13, 16) -----------------------------------
    M("M77", "mountopt/physics/bonded_block.py", "    return 1.0 + 2.0 * shape_k * S * S",
      "    return 1.0 + shape_k * S * S",
      BLK + "test_static_stiffness_and_sag_of_the_preset_blocks",
      "block compression: 1 + k_S S^2 for 1 + 2 k_S S^2"),
    M("M78", "mountopt/physics/bonded_block.py",
      "    return 1.0 / (1.0 + (4.0 / 9.0) * r * r / (1.0 + (2.0 / 3.0) * shape_k * S * S))",
      "    return 1.0 / (1.0 + (4.0 / 3.0) * r * r / (1.0 + (2.0 / 3.0) * shape_k * S * S))",
      BLK + "test_static_stiffness_and_sag_of_the_preset_blocks",
      "block shear: bending correction with 4/3 for 4/9"),
    M("M79", "mountopt/physics/bonded_block.py", "    return D / (4.0 * h)",
      "    return D / (2.0 * h)", BLK + "test_static_stiffness_and_sag_of_the_preset_blocks",
      "shape factor D/(2h) for D/(4h)"),
    M("M80", "mountopt/physics/statics.py", "    return K[1][2] / K[1][1], -K[0][2] / K[0][0]",
      "    return K[1][2] / K[1][1], K[0][2] / K[0][0]",
      DEC + "test_skewed_layout_against_hand_computation",
      "elastic centre: sign of b_e"),
    M("M81", "mountopt/physics/statics.py",
      "    return {c: K[i][j] / lib.sqrt(K[i][i] * K[j][j]) for c, (i, j) in _PAIRS.items()}",
      "    return {c: K[i][j] / lib.sqrt(K[i][i] * K[i][i]) for c, (i, j) in _PAIRS.items()}",
      DEC + "test_skewed_layout_against_hand_computation",
      "coupling coefficient K_ab/K_aa for K_ab/sqrt(K_aa K_bb)"),
    M("M82", "mountopt/studies/yield_design.py",
      "        chk = robust_check(res, dists, n=samples, executor=executor, seed=streams[r],",
      "        chk = robust_check(res, dists, n=samples, executor=executor, seed=streams[0],",
      "tests/studies/test_yield_design.py::test_the_judge_never_sees_a_draw_its_scenarios_"
      "came_from", "yield judged on the stream its scenarios were drawn from (seed reused)"),
    M("M83", "mountopt/design/uncertainty.py", "    lb = math.log(beta / (n + 1))",
      "    lb = math.log(beta / n)",
      "tests/design/test_uncertainty.py::test_wait_and_judge_matches_hand_solved_roots",
      "wait-and-judge: beta/N for beta/(N+1)"),
    # ---- the flexible frame and the rider (MODEL.md section 14, ISO 5349-1) -------------
    M("M84", "mountopt/physics/frame_condensation.py",
      "    lam_im = ca.mtimes(ca.DM(2.0 * zeta * w), omega)",
      "    lam_im = ca.mtimes(ca.DM(1.0 * zeta * w), omega)",
      "tests/physics/test_frame.py::test_frame_model_equals_dense_oracle",
      "frame: modal damping 2ζω_jω halved in the condensed receptance"),
    M("M85", "mountopt/vehicle/frame.py",
      "            dW = beta * (ep * c - em * half_1ps - sx - sigma * cx)",
      "            dW = beta * (ep * c - em * half_1ps + sx - sigma * cx)",
      "tests/vehicle/test_frame.py::test_plane_sections_rotation",
      "beam: sign of the sine term in dW/dξ (φ^x of plane sections)"),
    M("M86", "mountopt/physics/iso5349.py",
      "WH: dict[str, float] = dict(f1=10.0**0.8, f2=10.0**3.1, f3=100.0 / (2.0 * math.pi),",
      "WH: dict[str, float] = dict(f1=10.0**0.8, f2=10.0**3.0, f3=100.0 / (2.0 * math.pi),",
      "tests/physics/test_iso5349.py::test_wh_equals_iso_5349_1_table_a2_to_its_printed_figures",
      "Wh: band-limiting low-pass at 10^3.0 Hz, not 10^3.1 Hz"),
    M("M87", "mountopt/metrics/ride.py",
      "        c = ca.DM(ctx.model.point_rows(self.seat_x)[1][None, :])   # u_y of the seat",
      "        c = ca.DM(ctx.model.point_rows(self.seat_x)[0][None, :])   # u_y of the seat",
      "tests/metrics/test_receiver.py",
      "seat comfort reads u_x of the seat instead of u_y"),
    M("M88", "mountopt/physics/model.py",
      "        eta_re = w_re * Cg_re - w_im * Cg_im",
      "        eta_re = w_re * Cg_re + w_im * Cg_im",
      "tests/physics/test_frame.py::test_frame_model_equals_dense_oracle",
      "frame: η = Λ⁻¹∘(C·g) with the conjugate of Λ⁻¹ in its real part"),
    M("M89", "mountopt/cli/study_commands.py",
      '    weighting = None if args.weighting == "none" else args.weighting',
      "    weighting = None",
      "tests/cli/test_main.py::test_receiver_metrics_as_sweep_columns_are_the_oracle",
      "CLI receiver metrics: --weighting Wh ignored"),
    M("M90", "mountopt/metrics/transient_metrics.py",
      "        if tail <= out.refined_peak:",
      "        if True:",
      "tests/physics/test_road_transient.py",
      "Excursion: the record after the window left unchecked"),
    M("M91", "mountopt/physics/frame_condensation.py",
      "            c_new = [x - nab * y for x, y in zip(c_new, att[a][0])]",
      "            c_new = [x + nab * y for x, y in zip(c_new, att[a][0])]",
      "tests/physics/test_frame.py::test_frame_model_equals_dense_oracle",
      "frame, support form: the b's modal projections c_b + N_ab c_a (not Q's columns)"),
    M("M92", "mountopt/physics/frame_condensation.py",
      "        order = [*sprung, *(N_RIGID + e for e in supports), *free,",
      "        order = [*sprung, *free, *(N_RIGID + e for e in supports),",
      "tests/physics/test_frame.py::test_support_form_holds_its_precision_at_each_frequency_"
      "from_millihertz_up",
      "frame, support form: the front wheel eliminated before the supports (singular at "
      "its hop with undamped tyres)"),
    M("M93", "mountopt/physics/model.py",
      "                outs[kb] = outs[kb] + d_re * q_re - d_im * q_im",
      "                outs[kb] = outs[kb] + d_re * q_re + d_im * q_im",
      "tests/physics/test_frame.py::test_frame_model_equals_dense_oracle",
      "frame: the blocked force's part in η with the conjugate of D22 in its real part"),
    M("M94", "mountopt/physics/numeric_call.py",
      "    inputs = [np.ascontiguousarray(_shaped(a, fn.size_in(i)).T) for i, a in enumerate(args)]",
      "    inputs = [np.ascontiguousarray(_shaped(a, fn.size_in(i))) for i, a in enumerate(args)]",
      "tests/physics/test_numeric_call.py::test_matrix_row_and_column_inputs_and_outputs_in_"
      "their_layout",
      "call_numeric: a matrix input handed over in row-major order (CasADi reads columns)"),
    # ---- survivors that cannot change a user-visible number (argued) --------------------
    M("M75", "mountopt/design/scenarios.py", "            shift[index[n]] *= val",
      "            shift[index[n]] *= 1.0", _SCEN,
      "scenario scale: the shift left unscaled",
      argument="resolve_scenario applies every scale before any addition, so shift is 0.0 "
               "for every field when this line runs; 0.0 * val == 0.0 * 1.0, and no number "
               "can change (the line itself is dead and could be deleted)"),
    M("M76", "mountopt/vehicle/motor.py",
      "            return rpm_to_omega(rpm) * self.rolling_radius / self.reduction",
      "            return rpm_to_omega(rpm) * self.rolling_radius * self.reduction",
      ORD + "test_order_force_gradient_against_oracle_finite_differences",
      "speed tie of a symbolic rpm (the optimiser's order grid) inverted",
      argument="the symbolic branch only feeds the V column of the order points, and V "
               "enters the model only through the road input's wheelbase delay "
               "e^(-i w p/V) (MODEL.md 5); the order columns excite the powertrain "
               "channels alone (road weight 0), so no order force, moment or metric can "
               "change; the printed road speeds come from the numeric branch (M39)"),
)


# ----------------------------------------------------------------------------- machinery
def check_list(mutations: tuple[Mutation, ...], root: Path = ROOT) -> list[str]:
    """Problems of the list: unknown files, originals not found exactly once, duplicate ids."""
    errors = []
    seen: set[str] = set()
    for m in mutations:
        if m.id in seen:
            errors.append(f"{m.id}: duplicate id")
        seen.add(m.id)
        path = root / m.file
        if not path.is_file():
            errors.append(f"{m.id}: no file {m.file}")
            continue
        n = path.read_text().count(m.original)
        if n != 1:
            errors.append(f"{m.id}: the original text occurs {n} times in {m.file} "
                          f"(must be once): {m.original!r}")
        if m.original == m.replacement:
            errors.append(f"{m.id}: replacement equals the original")
        a, b = m.original.split("\n"), m.replacement.split("\n")
        if len(a) != len(b) or sum(x != y for x, y in zip(a, b)) != 1:
            errors.append(f"{m.id}: a mutation changes exactly one line (the original may "
                          "carry unchanged lines around it, to be unique)")
        if not m.tests:
            errors.append(f"{m.id}: names no test")
        for t in m.tests:
            file, _, node = t.partition("::")
            if not (root / file).is_file():
                errors.append(f"{m.id}: no test file {file}")
            elif node and f"def {node.split('[')[0]}(" not in (root / file).read_text():
                errors.append(f"{m.id}: no test {node.split('[')[0]} in {file}")
    return errors


def copy_tree(dest: Path, root: Path = ROOT) -> Path:
    """The working tree of ``root`` copied to ``dest/repo`` (no .git, venvs, caches)."""
    target = dest / "repo"
    shutil.copytree(root, target, ignore=_IGNORE, symlinks=True)
    return target


_RUNNER = (
    "import os, sys\n"
    "copy = os.path.realpath(sys.argv[1])\n"
    "import mountopt\n"
    "got = os.path.realpath(mountopt.__file__)\n"
    "assert got.startswith(copy + os.sep), ('mountopt imported from ' + got + ', not from the "
    "mutated copy ' + copy)\n"
    "import pytest\n"
    "sys.exit(pytest.main(sys.argv[2:]))\n"
)


def run_tests(copy: Path, tests: tuple[str, ...], first_failure: bool = True
              ) -> tuple[int, str, float]:
    """Run ``tests`` inside ``copy`` with the copy first on sys.path: (returncode, output, s)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(copy) + os.pathsep + env.get("PYTHONPATH", "")
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env.pop("PYTEST_ADDOPTS", None)
    args = [sys.executable, "-c", _RUNNER, str(copy), "-q", "-p", "no:cacheprovider", "-rf",
            "--no-header", *(["-x"] if first_failure else []), *tests]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(args, cwd=copy, env=env, capture_output=True, text=True,
                              timeout=TIMEOUT)
        rc, out = proc.returncode, proc.stdout + proc.stderr
    except subprocess.TimeoutExpired as err:
        rc, out = -9, f"timeout after {TIMEOUT:g} s\n{err.stdout or ''}"
    return rc, out, time.perf_counter() - t0


def _failed_test(out: str) -> str:
    m = re.search(r"^(?:FAILED|ERROR) (.+?)(?: - .*)?$", out, flags=re.MULTILINE)
    return m.group(1).strip() if m else ""


@dataclass
class Outcome:
    mutation: Mutation
    result: str          # caught, survived, argued, error
    catcher: str
    seconds: float
    detail: str = ""


def apply_mutation(copy: Path, m: Mutation) -> None:
    path = copy / m.file
    text = path.read_text()
    if text.count(m.original) != 1:
        raise SystemExit(f"{m.id}: the original text occurs {text.count(m.original)} times in "
                         f"{m.file}; fix the list.")
    path.write_text(text.replace(m.original, m.replacement))


def run_one(m: Mutation) -> Outcome:
    with tempfile.TemporaryDirectory(prefix=f"mutation_{m.id}_") as tmp:
        copy = copy_tree(Path(tmp))
        apply_mutation(copy, m)
        rc, out, secs = run_tests(copy, m.tests)
    if "not from the mutated copy" in out:
        raise SystemExit(f"{m.id}: the tests did not import the mutated copy:\n{out[-2000:]}")
    if rc == 0:
        res = "argued" if m.argument else "SURVIVED"
        return Outcome(m, res, "", secs)
    if rc == 1:
        return Outcome(m, "caught", _failed_test(out), secs)
    if rc == 5:
        return Outcome(m, "error", "", secs, "no tests collected: check the test ids")
    if rc == -9:
        return Outcome(m, "caught (timeout)", "", secs, "the tests hung")
    # 2: collection error / interrupted (e.g. the mutation breaks an import): still noticed
    return Outcome(m, f"caught (rc {rc})", _failed_test(out) or "collection/import error", secs,
                   out.strip().splitlines()[-1] if out.strip() else "")


def baseline(mutations: tuple[Mutation, ...]) -> None:
    """The union of the named tests on the unmutated copy: they must pass."""
    tests = tuple(dict.fromkeys(t for m in mutations for t in m.tests))
    with tempfile.TemporaryDirectory(prefix="mutation_baseline_") as tmp:
        copy = copy_tree(Path(tmp))
        rc, out, secs = run_tests(copy, tests, first_failure=False)
    print(f"baseline: {len(tests)} test ids on the unmutated copy, {secs:.0f} s, rc {rc}")
    if rc != 0:
        print(out[-4000:])
        raise SystemExit("baseline failed: a named test fails without any mutation.")


def table(outcomes: list[Outcome]) -> str:
    rows = [("id", "file", "description", "result", "catching test", "s")]
    for o in outcomes:
        m = o.mutation
        rows.append((m.id, m.file.removeprefix("mountopt/"), m.description, o.result,
                     (o.catcher or o.detail).removeprefix("tests/"), f"{o.seconds:.0f}"))
    w = [min(max(len(r[i]) for r in rows), cap) for i, cap in enumerate((5, 28, 60, 16, 90, 5))]

    def fmt(r: tuple) -> str:
        return " | ".join(str(c)[:w[i]].ljust(w[i]) for i, c in enumerate(r))

    lines = [fmt(rows[0]), "-+-".join("-" * x for x in w)]
    lines += [fmt(r) for r in rows[1:]]
    n = len(outcomes)
    caught = sum(o.result.startswith("caught") for o in outcomes)
    argued = sum(o.result == "argued" for o in outcomes)
    surv = sum(o.result == "SURVIVED" for o in outcomes)
    err = sum(o.result == "error" for o in outcomes)
    lines.append(f"{n} mutations: {caught} caught, {argued} survived with an argument, "
                 f"{surv} survived, {err} errors")
    return "\n".join(lines)


def markdown(outcomes: list[Outcome]) -> str:
    """The table in Markdown, nothing cut (for an issue note)."""
    lines = ["| id | file | mutation | result | catching test | s |",
             "|---|---|---|---|---|---|"]
    for o in outcomes:
        m = o.mutation
        what = o.catcher or o.detail or (f"argued: {m.argument}" if m.argument else "")
        lines.append(f"| {m.id} | {m.file.removeprefix('mountopt/')} | {m.description} | "
                     f"{o.result} | {what.removeprefix('tests/')} | {o.seconds:.0f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", action="append", default=[], metavar="ID",
                    help="run only this mutation (repeatable, or comma-separated)")
    ap.add_argument("--list", action="store_true", help="print the list and exit")
    ap.add_argument("--check", action="store_true",
                    help="check that every original text matches once, run nothing")
    ap.add_argument("--jobs", type=int, default=1, help="mutations run in parallel (1-2)")
    ap.add_argument("--markdown", action="store_true",
                    help="also print the table in Markdown, nothing cut")
    ap.add_argument("--no-baseline", action="store_true",
                    help="skip the run of the named tests on the unmutated copy")
    a = ap.parse_args(argv)
    errors = check_list(MUTATIONS)
    if errors:
        print("\n".join(errors), file=sys.stderr)
        return 2
    chosen = MUTATIONS
    if a.only:
        ids = {s.strip() for o in a.only for s in o.split(",") if s.strip()}
        unknown = ids - {m.id for m in MUTATIONS}
        if unknown:
            print(f"unknown mutation id(s): {sorted(unknown)}", file=sys.stderr)
            return 2
        chosen = tuple(m for m in MUTATIONS if m.id in ids)
    if a.list or a.check:
        if a.list:
            for m in chosen:
                old, new = next((x, y) for x, y in zip(m.original.split("\n"),
                                                        m.replacement.split("\n")) if x != y)
                print(f"{m.id}  {m.file}\n    - {old.strip()}\n    + {new.strip()}\n"
                      f"    {m.description}\n    tests: {', '.join(m.tests)}"
                      + (f"\n    argued: {m.argument}" if m.argument else ""))
        print(f"{len(chosen)} mutations, every original text found exactly once.")
        return 0
    if not a.no_baseline:
        baseline(chosen)
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=max(1, a.jobs)) as pool:
        outcomes = []
        for o in pool.map(run_one, chosen):
            outcomes.append(o)
            print(f"{o.mutation.id}: {o.result} {o.catcher} ({o.seconds:.0f} s)", flush=True)
    print()
    print(table(outcomes))
    if a.markdown:
        print()
        print(markdown(outcomes))
    print(f"total {time.perf_counter() - t0:.0f} s with --jobs {a.jobs}")
    return 0 if all(o.result.startswith("caught") or o.result == "argued"
                    for o in outcomes) else 1


if __name__ == "__main__":
    sys.exit(main())
