"""UFF dataset 58 and CSV files of frequency responses (MODEL.md section 15).

Round trips are exact (binary double, 17-digit CSV); a record written by
pyuff itself, with the node table of mountopt.physics.uff_export, reads back
with its DOFs, units and values; bad files are refused with the file, the
record (or line) and the field named.
"""

from __future__ import annotations

import numpy as np
import pytest
import pyuff

import mountopt as mo
from mountopt.errors import ConfigError
from mountopt.physics.measured_frf import MeasuredFRF
from mountopt.physics.uff_export import Channel

F = np.geomspace(2.0, 3000.0, 23)


@pytest.fixture(scope="module")
def response():
    model = mo.PlanarModel(mo.paper_2025(), mount_model="rod")
    return model.frequency_response(F, excitation="powertrain_fy")


def _record(**kw):
    rec = dict(type=58, binary=0, func_type=4, rsp_node=4, rsp_dir=2, ref_node=4, ref_dir=2,
               abscissa_spacing=0, abscissa_spec_data_type=18, abscissa_axis_units_lab="Hz",
               ordinate_spec_data_type=12, ordinate_axis_units_lab="m/s^2",
               orddenom_spec_data_type=13, orddenom_axis_units_lab="N", id1="bench test",
               x=np.array([10.0, 20.0, 40.0, 80.0]),
               data=np.array([1.0 + 2.0j, 3.0 - 1.0j, 0.5 + 0.25j, -2.0 + 0.0j]))
    rec.update(kw)
    return rec


def _write(path, *recs):
    path.write_bytes(b"")
    pyuff.UFF(str(path)).write_sets(list(recs), mode="add")
    return path


def test_model_response_round_trips_exactly(response, tmp_path):
    path = response.to_uff(tmp_path / "model.uff", quantity="acceleration")
    back = mo.io.read_frf(path)
    written = response.channels("acceleration")
    # 8 DOFs, P and S of 4 mounts, 4 mount forces, F_Tx and F_Ty
    assert len(back) == len(written) == 8 + 8 + 4 + 2
    assert np.array_equal(back.frequency, F)
    for a, b in zip(written, back.channels):
        assert (a.label, a.unit, a.response, a.reference) == (b.label, b.unit, b.response,
                                                                b.reference)
        assert np.array_equal(a.values, b.values)
    ch = back["front_vertical.S:acceleration/powertrain_fy"]
    # the frame end of a vertical mount is node 201, +Y; the reference the powertrain's +Y
    assert ch.response == (201, 2) and ch.reference == (4, 2) and ch.unit == "m/s^2/N"
    # its acceleration is -ω² times the displacement of the frame end
    assert np.array_equal(ch.values, -(2 * np.pi * F) ** 2 * response.mount_displacements[
        "front_vertical"][:, 1])
    assert back["theta:acceleration/powertrain_fy"].unit == "rad/s^2/N"
    assert back["F_Ty:force/powertrain_fy"].response == (1, 2)


def test_measured_set_round_trips_through_uff_and_csv(tmp_path):
    rng = np.random.default_rng(3)
    z = rng.standard_normal(F.size) + 1j * rng.standard_normal(F.size)
    coh = rng.uniform(0.5, 1.0, F.size)
    m = MeasuredFRF(frequency=F, channels=(
        Channel(name="y_p", quantity="acceleration", excitation="powertrain_fy", values=z,
                unit="m/s^2/N", response=(4, 2), reference=(4, 2), coherence=coh),
        Channel(name="k21", quantity="stiffness", excitation="u1", values=1e5 * z, unit="N/m",
                response=(2, 3), reference=(1, 3))))
    for back in (mo.io.read_frf(m.to_uff(tmp_path / "m.uff")),
                 mo.io.read_frf(m.to_csv(tmp_path / "m.csv"))):
        assert np.array_equal(back.frequency, F)
        assert back.labels == m.labels
        for a, b in zip(m.channels, back.channels):
            assert np.array_equal(a.values, b.values) and a.unit == b.unit
        assert np.array_equal(back["y_p"].coherence, coh)
        assert back["k21"].coherence is None


def test_a_record_written_by_pyuff_reads_with_its_dofs_units_and_values(tmp_path):
    rec = _record()
    coh = _record(func_type=6, data=np.array([0.9, 0.95, 1.0, 0.8]),
                  ordinate_spec_data_type=0, ordinate_axis_units_lab="NONE",
                  orddenom_spec_data_type=0, orddenom_axis_units_lab="NONE")
    force = _record(rsp_node=1, rsp_dir=1, ordinate_spec_data_type=9,
                    ordinate_axis_units_lab="NONE")
    m = mo.io.read_frf(_write(tmp_path / "bench.uff", rec, coh, force))
    a, b = m.channels
    assert (a.name, a.quantity, a.excitation, a.unit) == ("y_p", "acceleration",
                                                          "powertrain_fy", "m/s^2/N")
    assert a.response == (4, 2) and a.reference == (4, 2)
    # ASCII dataset 58 keeps 12 significant digits (E20.12), the abscissa E13.5
    assert np.allclose(a.values, rec["data"], rtol=1e-11, atol=0)
    assert np.allclose(m.frequency, rec["x"], rtol=1e-5)
    assert np.allclose(a.coherence, [0.9, 0.95, 1.0, 0.8], rtol=1e-11)
    # a force record without a unit label: the SI unit of its specific data type (9 -> N)
    assert (b.name, b.quantity, b.unit) == ("F_Tx", "force", "N/N")


@pytest.mark.parametrize("change, field", [
    (dict(x=np.array([10.0, 40.0, 20.0, 80.0])), "record 1: x"),
    (dict(x=np.array([0.0, 20.0, 40.0, 80.0])), "record 1: x"),
    (dict(ordinate_axis_units_lab="mm/s^2"), "record 1: ordinate_axis_units_lab"),
    (dict(orddenom_axis_units_lab="lbf"), "record 1: orddenom_axis_units_lab"),
    (dict(abscissa_axis_units_lab="rpm"), "record 1: abscissa_axis_units_lab"),
    (dict(abscissa_spec_data_type=17), "record 1: abscissa_spec_data_type"),
    (dict(func_type=2), "record 1: func_type"),
])
def test_bad_uff_records_are_named(tmp_path, change, field):
    path = _write(tmp_path / "bad.uff", _record(), _record(rsp_node=4, rsp_dir=1, **change))
    with pytest.raises(ConfigError) as info:
        mo.io.read_frf(path)
    assert str(path) in str(info.value) and field in str(info.value)


def test_wrong_dataset_type_missing_abscissa_and_nan(tmp_path):
    nodes = dict(type=15, node_nums=[1, 2], def_cs=[0, 0], disp_cs=[0, 0], color=[1, 1],
                 x=[0.0, 1.0], y=[0.0, 0.0], z=[0.0, 0.0])
    path = _write(tmp_path / "geometry.uff", nodes)
    with pytest.raises(ConfigError, match=r"record 0: type: dataset type 15"):
        mo.io.read_frf(path)
    # even spacing with a zero increment: no abscissa to speak of
    even = _write(tmp_path / "even.uff", _record(abscissa_spacing=1))
    text = even.read_text().replace("1.00000e+01  1.00000e+01", "1.00000e+01  0.00000e+00")
    even.write_text(text)
    with pytest.raises(ConfigError, match=r"record 0: abscissa_inc"):
        mo.io.read_frf(even)
    # pyuff writes NaN as 0, so a NaN can only come from another writer: put one in
    nan = _write(tmp_path / "nan.uff", _record())
    lines = nan.read_text().splitlines()
    lines[-3] = lines[-3][:13] + f"{'NaN':>20s}" + lines[-3][33:]
    nan.write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError, match=r"nan.uff: record 0: data: data \[2\] is \(nan"):
        mo.io.read_frf(nan)


def _csv(tmp_path, body, name="k.csv"):
    path = tmp_path / name
    path.write_text(body, encoding="utf-8")
    return path


def test_csv_stiffness_in_magnitude_and_phase(tmp_path):
    path = _csv(tmp_path, "frequency_hz,k21_mag,k21_phase_deg\n50,2e5,10\n100,2.1e5,12\n"
                          "200,2.3e5,15\n")
    m = mo.io.read_frf(path)
    c = m["k21"]
    assert (c.quantity, c.excitation, c.unit) == ("stiffness", "u1", "N/m")
    assert np.allclose(c.values[1], 2.1e5 * np.exp(1j * np.deg2rad(12.0)), rtol=1e-15)


@pytest.mark.parametrize("body, where", [
    ("frequency_hz,k21_re,k21_im\n50,1,2\n-100,1,2\n", "k.csv:3: frequency_hz"),
    ("frequency_hz,k21_re,k21_im\n0,1,2\n100,1,2\n", "k.csv:2: frequency_hz"),
    ("frequency_hz,k21_re,k21_im\n100,1,2\n50,1,2\n", "k.csv:3: frequency_hz"),
    ("frequency_hz,k21_re,k21_im\n50,1,2\n100,nan,2\n", "k.csv:3: k21_re"),
    ("frequency_hz,k21_re,k21_im\n50,1,2\n100,x,2\n", "k.csv:3: k21_re"),
    ("# channel k21: quantity=stiffness unit=kN/mm\nfrequency_hz,k21_re,k21_im\n50,1,2\n",
     "k.csv: channel k21: unit"),
    ("k21_re,k21_im\n1,2\n", "k.csv:1:"),
])
def test_bad_csv_is_named(tmp_path, body, where):
    with pytest.raises(ConfigError) as info:
        mo.io.read_frf(_csv(tmp_path, body))
    assert where in str(info.value)


def test_a_phase_in_radians_under_a_degree_header_is_refused(tmp_path):
    f = np.geomspace(50, 5000, 30)
    phase_rad = np.linspace(0.1, 2.9, f.size)           # what a rod's k_21 phase does in rad
    rows = "\n".join(f"{a},{1e5},{b}" for a, b in zip(f, phase_rad))
    path = _csv(tmp_path, "frequency_hz,k21_mag,k21_phase_deg\n" + rows + "\n")
    with pytest.raises(ConfigError, match=r"k21_phase_deg.*look like radians"):
        mo.io.read_frf(path)
    m = mo.io.read_frf(path, phase_check=False)        # the user says they are degrees
    assert np.allclose(np.angle(m["k21"].values), np.deg2rad(phase_rad))


def test_compare_gives_zero_misfit_against_itself_and_the_misfit_of_a_known_error(response):
    chans = [c for c in response.channels("acceleration") if c.name in ("y_p", "front_vertical.S")]
    m = MeasuredFRF(frequency=F, channels=tuple(chans))
    assert all(v < 1e-15 for v in response.compare(m, plot=False)["misfit"].values())
    # a measurement 10 % larger everywhere and 0.05 rad behind: sqrt(ln(1.1)² + 0.05²)
    from dataclasses import replace
    off = MeasuredFRF(frequency=F, channels=tuple(replace(c, values=c.values * 1.1
                                                          * np.exp(-0.05j)) for c in chans))
    mis = response.compare(off, plot=False)["misfit"]
    assert mis[chans[0].label] == pytest.approx(np.hypot(np.log(1.1), 0.05), rel=1e-12)


def test_compare_refuses_a_channel_that_does_not_move(response):
    # the horizontal mounts' frame ends sit on the rigid frame: exactly 0, no log-magnitude
    still = [c for c in response.channels("acceleration") if c.name == "front_horizontal.S"]
    assert still and not np.any(still[0].values)
    with pytest.raises(mo.MountoptError, match=r"front_horizontal\.S.*model's response is "
                                               r"exactly 0 at 23 of 23"):
        response.compare(MeasuredFRF(frequency=F, channels=tuple(still)), plot=False)
    from dataclasses import replace
    moving = [c for c in response.channels("acceleration") if c.name == "y_p"][0]
    gap = replace(moving, values=np.where(F > 100.0, 0.0, moving.values))
    with pytest.raises(mo.MountoptError, match=r"the measurement is exactly 0 .* Hz"):
        response.compare(MeasuredFRF(frequency=F, channels=(gap,)), plot=False)


def test_a_blocks_shear_force_is_its_own_record(tmp_path):
    from dataclasses import replace
    v = mo.paper_2025()
    v = replace(v, mounts=tuple(replace(m, block=True) for m in v.mounts))
    model = mo.PlanarModel(v, mount_model="spring")
    fr = model.frequency_response(F[:5], excitation="powertrain_fy")
    back = mo.io.read_frf(fr.to_uff(tmp_path / "blocks.uff", include=("mount_forces",)))
    ch = back["front_vertical.shear_force:force/powertrain_fy"]
    # node 400 + 1, along t = e turned by +90°: -X for a vertical block
    assert ch.response == (401, -1)
    assert np.array_equal(ch.values, fr.mount_forces["front_vertical.shear"])
    assert np.array_equal(fr.channel("front_horizontal.shear_force", "force"),
                          fr.mount_forces["front_horizontal.shear"])


def test_compare_draws_model_and_measurement_per_channel(response):
    import matplotlib.pyplot as plt
    chans = [c for c in response.channels("acceleration") if c.name in ("y_p", "x_p")]
    out = response.compare(MeasuredFRF(frequency=F, channels=tuple(chans)))
    mag, phase = out["axes"]
    # per channel: the measurement (dots) and the model (line), in magnitude and phase
    assert len(mag.get_lines()) == len(phase.get_lines()) == 2 * len(chans)
    assert np.allclose(mag.get_lines()[1].get_ydata(), np.abs(response.acceleration(chans[0].name)))
    plt.close(mag.figure)
