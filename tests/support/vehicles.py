"""Vehicles the tests share: randomly perturbed presets and a decoupled layout."""

import dataclasses
import math

import numpy as np

from mountopt import Material, Mount, Point, paper_2025


def perturbed_vehicle(seed: int, third_mount: bool = True):
    """The preset with every scalar scaled by U(0.8, 1.25), mounts of their own
    geometry and material, plus (optionally) a third, inclined mount."""
    rng = np.random.default_rng(seed)
    v = paper_2025()

    def jitter(x):
        return float(x * rng.uniform(0.8, 1.25))

    scal = {f: jitter(getattr(v, f)) for f in ("m", "I", "m_f", "m_r", "m_p", "I_p", "k_f",
                                                "k_r", "c_f", "c_r", "k_pf", "k_pr", "c_pf",
                                                "c_pr", "x_sa", "y_sa", "k_sa")}
    scal["phi"] = float(rng.uniform(-0.3, 0.4))
    scal["b"] = float(rng.uniform(0.5, 0.9))
    mounts = []
    for mt in v.mounts:
        mat = dataclasses.replace(mt.material, E0=jitter(mt.material.E0),
                                  E_beta=jitter(mt.material.E_beta),
                                  alpha=float(rng.uniform(0.05, 0.5)),
                                  beta=float(rng.uniform(0.2, 0.6)), rho=jitter(1100.0))
        P = Point(x=mt.on_powertrain.x + rng.normal(0, 0.02),
                  y=mt.on_powertrain.y + rng.normal(0, 0.02))
        S = Point(x=mt.on_frame.x + rng.normal(0, 0.02), y=rng.normal(0, 0.02))
        mounts.append(dataclasses.replace(mt, D=jitter(mt.D), h=jitter(mt.h), material=mat,
                                          on_powertrain=P, on_frame=S,
                                          angle=mt.angle + rng.normal(0, 0.05)))
    if third_mount:
        mounts.append(Mount(name="top_inclined", angle=math.radians(55.0),
                            on_powertrain=Point(x=0.05, y=0.15),
                            on_frame=Point(x=0.1, y=0.08), D=0.03, h=0.05,
                            material=dataclasses.replace(v.mounts[0].material, E0=4e6)))
    return dataclasses.replace(v, mounts=tuple(mounts), **scal)


def decoupled(a=0.2, h=0.04, E0=5.5e6):
    """Vertical mounts at (±a, 0), horizontal mounts at y = 0, P = S: the bounce, pitch
    and fore-aft modes and the sag of the powertrain in closed form."""
    v = paper_2025()
    mat = Material(E0=E0, E_alpha=0.0, E_beta=0.0, tau=1e-9, alpha=0.1, beta=0.3, rho=1100.0)
    pts = {"fv": (a, math.pi / 2), "rv": (-a, math.pi / 2), "fh": (a, 0.0), "rh": (-a, 0.0)}
    mounts = tuple(Mount(name=n, angle=ang, on_powertrain=Point(x=x, y=0.0),
                         on_frame=Point(x=x, y=0.0), D=0.04, h=h, material=mat)
                   for n, (x, ang) in pts.items())
    return dataclasses.replace(v, mounts=mounts)
