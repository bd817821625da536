"""Model updating to measured FRFs (MODEL.md section 15), posed as a design problem.

Noiseless data of a perturbed vehicle give back its parameters to 1e-6; with
noise, the identified values lie within three standard errors of the truth
in at least 95 % of seeded repetitions; a parameter that does not enter the
measured outputs (the WLF constant C1 of a mount at its reference
temperature: a_T = 10^(−C1·0/C2) = 1 whatever C1) is flagged, not fixed.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import mountopt as mo
from mountopt.errors import ParameterError
from mountopt.physics.measured_frf import MeasuredFRF
from mountopt.studies.model_update import UNSEEN, update_model

TRUTH = {"c_f": 1.3e3, "c_r": 1.12e3, "mounts.*.material.E0": 6.325e6,
         "mounts.*.material.E_beta": 297.9e6, "mounts.*.material.rho": 1210.0}
POINTS = ("front_vertical.P", "front_vertical.S", "rear_vertical.P", "rear_vertical.S")


@pytest.fixture(scope="module")
def model():
    return mo.PlanarModel(mo.paper_2025(), mount_model="rod")


def _measured(model, n=60, sigma=0.0, seed=0):
    f = np.geomspace(1.0, 2000.0, n)
    fr = model.frequency_response(f, excitation="powertrain_fy",
                                  params=model.parameters(TRUTH))
    rng = np.random.default_rng(seed)
    chans = []
    for c in fr.channels("acceleration", include=("mount_ends",)):
        if c.name in POINTS:
            noise = np.exp(sigma * (rng.standard_normal(n) + 1j * rng.standard_normal(n)))
            chans.append(dataclasses.replace(c, values=c.values * noise))
    return MeasuredFRF(frequency=f, channels=tuple(chans))


def test_noiseless_data_give_back_the_perturbed_vehicle_and_an_unseen_parameter_is_flagged(
        model):
    up = update_model(model, _measured(model), [*TRUTH, "mounts.*.material.C1"])
    assert up.success
    for k, v in TRUTH.items():
        assert up.values[k] == pytest.approx(v, rel=1e-6), k
        assert up.verdict[k] == "identified"
    assert up.verdict["mounts.*.material.C1"] == UNSEEN
    assert up.values["mounts.*.material.C1"] == up.initial["mounts.*.material.C1"]
    assert up.std_errors["mounts.*.material.C1"] == np.inf
    assert not up.identifiable["mounts.*.material.C1"]
    # the updated vehicle carries the values, every mount the tied ones
    assert up.vehicle.c_f == pytest.approx(1.3e3, rel=1e-6)
    assert all(m.material.rho == pytest.approx(1210.0, rel=1e-6) for m in up.vehicle.mounts)
    assert max(up.misfit_after.values()) < 1e-6 < min(up.misfit_before.values())


def test_noisy_data_lie_within_three_standard_errors(model):
    hits = total = 0
    for seed in range(4):
        up = update_model(model, _measured(model, n=50, sigma=0.02, seed=seed), list(TRUTH))
        tab = up.table(truth=TRUTH)
        hits += int((tab["error_in_se"].abs() <= 3).sum())
        total += len(TRUTH)
        assert up.s == pytest.approx(0.02 * np.sqrt(np.mean(up.extra["metric"].weights[
            "front_vertical.P:acceleration/powertrain_fy"])), rel=0.25)
    assert hits >= 0.95 * total


def test_bad_arguments_are_refused(model):
    m = _measured(model, n=10)
    with pytest.raises(ParameterError, match=r"'c_x' matches no parameter"):
        update_model(model, m, ["c_x"])
    with pytest.raises(ParameterError, match=r"bounds of 'c_f'.*c_f must be"):
        update_model(model, m, ["c_f"], bounds={"c_f": (-1.0, 2e3)})
    with pytest.raises(ParameterError, match=r"parameters must be a non-empty sequence"):
        update_model(model, m, "c_f")
    with pytest.raises(ParameterError, match=r"measured must be a MeasuredFRF"):
        update_model(model, 3.0, ["c_f"])
