"""The flexible frame in the model (MODEL.md section 14) against the independent oracle.

The oracle (tests/support/oracle.py) assembles every DOF densely, the frame's modal
coordinates included, with no package code; the model's condensed graph must agree
to 1e-9. Limits: n_m = 0 is bit-identical to no frame, a stiff frame tends to the
rigid one, a receiver with no frame moves with the rigid-body kinematics.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import oracle
import pytest

from mountopt.errors import ParameterError
from mountopt.physics.model import PlanarModel
from mountopt.vehicle import FrameModes, paper_2025, paper_2025_blocks, uniform_beam_frame

F = np.array([3.0, 40.0, 700.0, 1500.0, 3100.0])


def _random_frame(vehicle, n=3, seed=1):
    rng = np.random.default_rng(seed)
    pts = vehicle.frame_points()
    return FrameModes.from_arrays([150.0, 900.0, 2300.0][:n], [0.03, 0.005, 0.1][:n],
                                  {p: (0.2 * rng.normal(size=n), 0.2 * rng.normal(size=n))
                                   for p in pts}, pts)


def _rel(a, b):
    scale = float(np.max(np.abs(b)))
    return float(np.max(np.abs(a - b))) / (scale if scale > 0 else 1.0)


def _assert_oracle(model, r, o):
    """Every DOF (rigid and modal), mount force, blocked force and receiver of the response
    ``r`` equals the oracle's ``o`` to 1e-9."""
    X = np.column_stack([r[d] for d in model.dofs])
    assert _rel(X, np.column_stack([o["x"], o["eta"]])) < 1e-9
    for k, Fo in o["mount_force"].items():
        assert _rel(r.mount_forces[k], Fo) < 1e-9
        assert _rel(r.blocked_forces[k], o["blocked_force"][k]) < 1e-9
    for k, uo in o["receivers"].items():
        assert _rel(r.receivers[k], uo) < 1e-9


@pytest.mark.parametrize("case", ["beam_pads_spring", "random_blocks_chain"])
def test_frame_model_equals_dense_oracle(case):
    if case == "beam_pads_spring":
        veh = dataclasses.replace(paper_2025(), frame=uniform_beam_frame(paper_2025(),
                                                                         n_modes=6))
        rep, N = "spring", 0
    else:
        base = paper_2025_blocks()
        veh = dataclasses.replace(base, frame=_random_frame(base))
        rep, N = "chain", 4
    model = PlanarModel(veh, mount_model=rep, n_elements=N)
    for exc in ("road", "powertrain_fy"):
        r = model.frequency_response(F, excitation=exc)
        _assert_oracle(model, r, oracle.response(veh, F, 30.0, exc, mount_model=rep,
                                                 n_elements=N))


@pytest.mark.parametrize("tyres", ["preset", "undamped"])
def test_support_form_holds_its_precision_at_each_frequency_from_millihertz_up(tyres):
    """The beam's preset, both suspensions moved: the sprung body's (y, θ) are eliminated
    first through the supports, then the wheels (condense_frame); every DOF agrees with
    the oracle to 1e-9 of the largest at each frequency, down to 0.1 mHz where −ω²M is
    1e-8 of its 1 Hz value, and so does each mount's force under the powertrain's (the
    road's mount forces vanish as ω², a difference of the ends' motions as ill-conditioned
    in the oracle). With undamped tyres, at each wheel's hop on its tyre alone, where
    the wheel's own pivot would vanish."""
    base = paper_2025()
    f = np.array([1e-4, 1e-2, 0.3, 4.0, 5000.0])
    if tyres == "undamped":
        base = dataclasses.replace(base, c_pf=0.0, c_pr=0.0)
        f = np.sqrt(base.k_pf / np.array([base.m_f, base.m_r])) / (2 * np.pi)
    veh = dataclasses.replace(base, frame=uniform_beam_frame(base, n_modes=6))
    model = PlanarModel(veh, mount_model="chain", n_elements=3)
    for exc in ("road", "powertrain_fy"):
        r = model.frequency_response(f, excitation=exc)
        o = oracle.response(veh, f, 30.0, exc, mount_model="chain", n_elements=3)
        pairs = [(np.column_stack([r[d] for d in model.dofs]),
                  np.column_stack([o["x"], o["eta"]]))]
        if exc == "powertrain_fy":
            pairs += [(r.mount_forces[k][:, None], v[:, None])
                      for k, v in o["mount_force"].items()]
        for a, b in pairs:
            err = np.abs(a - b).max(axis=1) / np.abs(b).max(axis=1)
            assert err.max() < 1e-9, (exc, err)


def test_attachment_the_modes_do_not_move_equals_dense_oracle():
    """Tabulated zero shapes at a suspension and at a mount: condense_frame puts those two
    elements back whole into the rigid block (assemble left their sprung end free)."""
    base = paper_2025()
    fr = _random_frame(base)
    zero = (0.0,) * fr.n_modes
    shapes = {p: ((zero, zero) if p in ("front_suspension", "rear_vertical") else fr.shape(p))
              for p in fr.points}
    veh = dataclasses.replace(base, frame=FrameModes.from_arrays(
        fr.frequencies, fr.damping, shapes, dict(zip(fr.points, fr.coordinates))))
    model = PlanarModel(veh, mount_model="chain", n_elements=4)
    r = model.frequency_response(F, excitation="road")
    _assert_oracle(model, r, oracle.response(veh, F, 30.0, "road", mount_model="chain",
                                             n_elements=4))


def test_zero_modes_is_bit_identical_and_receiver_is_rigid_kinematics():
    veh = paper_2025()
    empty = FrameModes.from_arrays([], [], {p: ([], []) for p in veh.frame_points()},
                                   veh.frame_points())
    r0 = PlanarModel(veh, n_elements=3).frequency_response(F, excitation="powertrain_fy")
    r1 = PlanarModel(dataclasses.replace(veh, frame=empty),
                     n_elements=3).frequency_response(F, excitation="powertrain_fy")
    assert list(r1.responses) == list(r0.responses)
    for d in r0.responses:
        assert np.array_equal(r0[d], r1[d])
    for k in r0.mount_forces:
        assert np.array_equal(r0.mount_forces[k], r1.mount_forces[k])
        assert np.array_equal(r0.blocked_forces[k], r0.mount_forces[k])
    # a vehicle of another frame as params: refused (the frame is built into the graph)
    with pytest.raises(ParameterError, match="another frame"):
        PlanarModel(veh, n_elements=3).parameters(
            dataclasses.replace(veh, frame=uniform_beam_frame(veh, n_modes=2)))
    # a receiver at the centre of mass, and one off it, on a rigid frame
    a, b = veh.receiver_points["handlebar"].x, veh.receiver_points["handlebar"].y
    assert np.allclose(r0.receiver("seat", "displacement", "y"), r0["y"], rtol=1e-13, atol=0)
    assert np.allclose(r0.receiver("seat", "displacement", "x"), 0.0, atol=0)
    assert np.allclose(r0.receiver("handlebar", "displacement", "y"), r0["y"] + a * r0["theta"],
                       rtol=1e-12, atol=0)
    assert np.allclose(r0.receiver("handlebar", "acceleration", "x"),
                       (2 * np.pi * F) ** 2 * b * r0["theta"], rtol=1e-12, atol=0)


def test_stiff_frame_tends_to_rigid():
    veh = paper_2025()
    rigid = PlanarModel(veh, mount_model="spring").frequency_response(
        F, excitation="powertrain_fy")
    errs = []
    for f1 in (1e3, 1e5):
        fr = uniform_beam_frame(veh, f1=f1, n_modes=3)
        r = PlanarModel(dataclasses.replace(veh, frame=fr), mount_model="spring"
                        ).frequency_response(F, excitation="powertrain_fy")
        errs.append(max(_rel(r.mount_forces[k], rigid.mount_forces[k])
                        for k in rigid.mount_forces))
    # the frame's compliance falls as 1/f_1²: 100× stiffer, 1e4× closer
    assert errs[1] < 1e-5 and errs[1] < 1e-3 * errs[0]


def test_orders_transient_modes_and_sensitivity_read_the_frame():
    from mountopt.analysis import frequency_sensitivity
    from mountopt.modal import assemble_system
    from mountopt.physics import Bump
    from mountopt.vehicle import Point

    base = paper_2025()
    veh = dataclasses.replace(base, frame=uniform_beam_frame(base, n_modes=4))
    model = PlanarModel(veh, mount_model="spring")
    fr = veh.frame
    # orders: each receiver's rows are its kinematics of the run-up's own DOFs
    o = model.order_response(rpm=[1500.0, 4500.0])
    for name, pt in veh.receivers:
        phx, phy = fr.shape(name)
        uy = o.responses["y"] + pt.x * o.responses["theta"] + sum(
            c * o.responses[f"eta_{j + 1}"] for j, c in enumerate(phy))
        ux = -pt.y * o.responses["theta"] + sum(
            c * o.responses[f"eta_{j + 1}"] for j, c in enumerate(phx))
        assert _rel(o.receivers[name][..., 1], uy) < 1e-12
        assert _rel(o.receivers[name][..., 0], ux) < 1e-12
    # transient: the seat of section 6 reads the frame's shapes (seat_x = 0: receiver "seat")
    tr = model.transient(Bump(height=0.02, length=0.5), speed=10.0, check=False)
    assert _rel(tr.receiver_accelerations["seat"][:, 1], tr.seat_acceleration) < 1e-12
    # modes: the modal system's dense dynamic stiffness is the oracle's
    for f in (50.0, 1200.0):
        K, _, _ = oracle.assemble(veh, f, 30.0, mount_model="spring")
        T = assemble_system(veh, mount_model="spring").dynamic_stiffness(f)
        assert _rel(T, K) < 1e-12
    # a mount's position along the beam: the graph's derivative against rebuilt vehicles
    s = frequency_sensitivity(model, "FT", ["mounts.front_vertical.on_frame.x"],
                              [300.0, 1500.0], excitation="powertrain_fy")
    x0, h = veh.mount("front_vertical").on_frame.x, 1e-5

    def ft(x):
        moved = tuple(dataclasses.replace(mt, on_frame=Point(x=x, y=mt.on_frame.y))
                      if mt.name == "front_vertical" else mt for mt in veh.mounts)
        m = PlanarModel(dataclasses.replace(veh, mounts=moved), mount_model="spring")
        return m.frequency_response([300.0, 1500.0], speed=20.0,
                                    excitation="powertrain_fy").transmitted_force_norm

    fd = x0 * (np.log(ft(x0 + h)) - np.log(ft(x0 - h))) / (2 * h)
    assert np.allclose(s.ravel(), fd, rtol=1e-5)


@pytest.mark.skipif(__import__("shutil").which("gcc") is None, reason="needs gcc")
def test_compiled_frame_model_equals_dense_oracle():
    """Compiled, the modal stage runs inside the per-frequency function (interpreted, over
    all frequencies outside it): the same numbers, against the oracle."""
    base = paper_2025_blocks()
    veh = dataclasses.replace(base, frame=_random_frame(base))
    model = PlanarModel(veh, mount_model="chain", n_elements=4, jit=True)
    r = model.frequency_response(F, excitation="powertrain_fy")
    _assert_oracle(model, r, oracle.response(veh, F, 30.0, "powertrain_fy",
                                             mount_model="chain", n_elements=4))
