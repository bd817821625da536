"""Problem files (TOML with units): shipped files = the Python problems, exact round trips of
problems built in Python, units of every field, errors naming key and line, the CLI."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from mountopt.problems import hf_force, hf_force_blocks, ride_comfort

from mountopt import paper_2025
from mountopt.cli import main
from mountopt.design import (
    Constraint,
    DesignProblem,
    DesignVariable,
    MountSystemModeBounds,
    at_least,
    at_most,
    not_worse_than,
    solve,
)
from mountopt.design.nlp import build_nlp
from mountopt.errors import ConfigError, NotRepresentable
from mountopt.io import (
    dump_problem,
    is_problem_file,
    load_problem_file,
    loads_problem,
    problems_equal,
    save_problem_file,
    save_vehicle,
    shipped_problem_files,
)
from mountopt.metrics import (
    MountMass,
    ParameterCombination,
    ParameterExpression,
    ParameterMetric,
    PeakForce,
    RideComfort,
    StaticSag,
)

SMALL = """\
name = "small"
vehicle = "paper_2025"
mount_model = "spring"
n_elements = 0

[[variables]]
path = "mounts.*.material.E0"
name = "E0"
lower = "2 MPa"
upper = "15 MPa"

[[variables]]
position = { mount = "front_vertical", axis = "x" }
lower = "250 mm"
upper = "400 mm"

[objective]
type = "PeakForce"
band = ["1 kHz", "5 kHz"]
n_frequencies = 20

[[constraints]]
type = "at_most"
metric = "StaticSag"
upper = "5 mm"

[[constraints]]
type = "MountSystemModeBounds"
f_min = "5 Hz"
f_max = "14 Hz"

[[constraints]]
type = "not_worse_than"
fraction = 0.05
metric = { type = "RideComfort", road = "average", speeds = "20 m/s", n_frequencies = 32 }

[solver]
jit = false
[solver.ipopt]
max_iter = 100
"""


def small_python_problem() -> DesignProblem:
    return DesignProblem(
        paper_2025(),
        [DesignVariable("mounts.*.material.E0", 2e6, 15e6, name="E0"),
         DesignVariable.position("front_vertical", "x", 0.25, 0.4)],
        PeakForce(band=(1000.0, 5000.0), n_frequencies=20),
        [at_most(StaticSag(), 5e-3), MountSystemModeBounds(f_min=5.0, f_max=14.0),
         not_worse_than(RideComfort(road="average", speeds=20.0, n_frequencies=32), 0.05)],
        mount_model="spring", n_elements=0, name="small")


def assert_same_nlp(a: DesignProblem, b: DesignProblem) -> None:
    """Same NLP: dimensions, bounds, names and the objective and constraints at x0."""
    na, nb = build_nlp(a), build_nlp(b)
    assert na.x_names == nb.x_names and na.g_names == nb.g_names
    for k in ("x0", "lbx", "ubx", "lbg", "ubg"):
        np.testing.assert_array_equal(getattr(na, k), getattr(nb, k), err_msg=k)
    fa, ga = na.fun(na.x0, na.param_vector())
    fb, gb = nb.fun(nb.x0, nb.param_vector())
    assert float(fa) == float(fb)
    np.testing.assert_array_equal(np.array(ga), np.array(gb))
    for (wa, ma), (wb, mb) in zip(a.terms, b.terms):
        assert wa == wb and ma.numeric(a.model, a.p0) == mb.numeric(b.model, b.p0)


def line_of(text: str, snippet: str) -> int:
    hits = [i + 1 for i, ln in enumerate(text.splitlines()) if snippet in ln]
    assert len(hits) == 1, (snippet, hits)
    return hits[0]


# --------------------------------------------------------------------------- shipped files

@pytest.mark.parametrize("module", [hf_force, ride_comfort, hf_force_blocks],
                         ids=["hf_force", "ride_comfort", "hf_force_blocks"])
def test_shipped_file_is_the_python_problem(module):
    stem = module.__name__.rsplit(".", 1)[-1]
    spec = load_problem_file(shipped_problem_files()[stem])
    ref = module.make_problem()
    assert problems_equal(spec.problem, ref)
    for b_file, b_ref in zip(spec.problem.bound, ref.bound):   # bounds, exactly
        assert (b_file.var.lower, b_file.var.upper) == (b_ref.var.lower, b_ref.var.upper)
        assert b_file.index == b_ref.index and b_file.coef == b_ref.coef
    assert_same_nlp(spec.problem, ref)
    n_t = 1 if stem.startswith("hf_force") else 0         # the epigraph variable of the peak
    assert build_nlp(spec.problem).x0.size == 10 + n_t + 12    # z, t, two 3x3 mode factors
    # the file solves as the script does: its IPOPT options are the script's
    assert spec.solve_options.pop("options", {}) == getattr(module, "IPOPT_OPTIONS", {})
    assert set(spec.solve_options) == {"jit", "refine"}


def test_the_example_of_the_module_docstring_reads():
    import textwrap

    import mountopt.io.problem_file as pf
    doc = pf.__doc__.split("::\n\n", 1)[1]
    block = doc[:re.search(r"\n(?=\S)", doc).start()]   # up to the first unindented line
    spec = loads_problem(textwrap.dedent(block))
    assert spec.problem.variable_names == ["D_vertical", "front_vertical.x"]
    assert spec.solve_options["x0"] == {"D_vertical": pytest.approx(0.045)}
    assert spec.solve_options["limits"] == {"static_sag": pytest.approx(0.004)}


def test_shipped_files_run_by_name_and_names_stay_modules():
    assert {"hf_force", "ride_comfort"} <= set(shipped_problem_files())
    assert is_problem_file("hf_force.toml") and not is_problem_file("hf_force")


# --------------------------------------------------------------------------- round trips

def rich_problem() -> tuple[DesignProblem, dict]:
    """Every supported metric, constraint, variable form and model option."""
    v = paper_2025()
    v = dataclasses.replace(v, m=201.25, phi=math.radians(11.0))     # inline [vehicle]
    V = DesignVariable
    variables = [
        V("mounts.front_vertical.D", 0.02, 0.08, ties=("mounts.rear_vertical.D",), name="D_v"),
        V("mounts.*.material.E_beta", 5e7, 1e9, initial=3.0e8, name="E_beta"),
        V("mounts.front_horizontal.h", 0.015, 0.08, scale="linear",
          ties=("mounts.rear_horizontal.h",), tie="scale"),
        V("k_f", 1e4, 3e4, scale=1e4, name="k_f"),
        V("mounts.front_vertical.angle", math.radians(80.0), math.radians(100.0),
          scale="linear", ties=("mounts.rear_vertical.angle",), tie="shift", name="tilt"),
        V.position("front_horizontal", "y", -0.03, 0.07, name="y_fh"),
        V.position("rear_horizontal", "y", -0.105, -0.005, initial=-0.05),
    ]
    comfort = RideComfort(road=5e-5, speeds=(10.0, 25.0), weights=(1.0, 3.0), seat_x=0.1,
                          band=(0.5, 40.0), n_frequencies=24, weighting=None, name="a_rms")
    spacing = ParameterCombination({"mounts.front_vertical.on_powertrain.x": 1.0,
                                    "mounts.rear_vertical.on_powertrain.x": -1.0},
                                   name="spacing", unit="m")
    problem = DesignProblem(
        v, variables,
        [(0.7, PeakForce(band=(800.0, 3000.0), n_frequencies=12, excitation="powertrain_moment",
                         spacing="log", speed=15.0)),
         (0.3, RideComfort(road="B", n_frequencies=20, weighting="Wd"))],
        [at_most(StaticSag(point=(0.1, -0.02), gravity=9.81), 6e-3, name="sag_front"),
         at_least(spacing, 0.5), at_most(MountMass(mounts=("front_vertical", "rear_vertical")),
                                         0.3),
         Constraint(comfort, lower=0.5, upper=1.5, relative=True),
         Constraint(StaticSag(), lower=1e-3, upper=6e-3),
         not_worse_than(PeakForce(n_frequencies=10), 0.25),
         MountSystemModeBounds(f_min=4.5, modulus="static", name="modes")],
        mount_model={"front_vertical": "chain", "rear_vertical": "rod",
                     "front_horizontal": "spring", "rear_horizontal": "chain"},
        n_elements={"front_vertical": 3, "rear_vertical": 0, "front_horizontal": 0,
                    "rear_horizontal": 2}, name="rich problem")
    opts = {"options": {"max_iter": 50, "tol": 1e-7, "mu_strategy": "monotone"}, "jit": False,
            "refine": False, "max_refinements": 2, "peak_rtol": 1e-4, "verify_factor": 3,
            "x0": {"D_v": 0.05, "y_fh": 0.01}}
    return problem, opts


def test_python_problem_round_trips_exactly():
    problem, opts = rich_problem()
    text = dump_problem(problem, opts, description="round trip")
    spec = loads_problem(text)
    assert problems_equal(spec.problem, problem)
    assert spec.solve_options == opts and spec.description == "round trip"
    assert_same_nlp(spec.problem, problem)
    assert loads_problem(spec.dumps()).dumps() == spec.dumps()      # a fixed point
    assert "[vehicle]" in text and 'm = "201.25 kg"' in text        # not the preset: inline


def test_round_trip_with_a_vehicle_file_and_the_same_solve(tmp_path):
    vehicle = dataclasses.replace(paper_2025(), k_f=16e3)
    save_vehicle(vehicle, tmp_path / "bike.toml")
    text = SMALL.replace('vehicle = "paper_2025"', 'vehicle = "bike.toml"')
    (tmp_path / "small.toml").write_text(text)
    spec = load_problem_file(tmp_path / "small.toml")
    assert spec.problem.vehicle == vehicle
    ref = dataclasses.replace(small_python_problem(), vehicle=vehicle)
    assert problems_equal(spec.problem, ref)
    save_problem_file(ref, tmp_path / "again.toml", spec.solve_options)
    again = load_problem_file(tmp_path / "again.toml")
    assert problems_equal(again.problem, ref) and again.solve_options == spec.solve_options
    r1 = spec.solve(quiet=True)
    r2 = solve(ref, quiet=True, options={"max_iter": 100})
    assert r1.success and r2.success
    assert r1.x == r2.x and r1.fun == r2.fun          # the same NLP: the same iterates


def test_preset_vehicle_is_written_by_name():
    text = dump_problem(small_python_problem())
    assert 'vehicle = "paper_2025"' in text and "[vehicle]" not in text
    assert "[vehicle]" in dump_problem(small_python_problem(), inline_vehicle=True)


def test_weighted_objective_and_metric_defaults_from_a_short_file():
    text = SMALL.replace('[objective]\ntype = "PeakForce"\nband = ["1 kHz", "5 kHz"]\n'
                         'n_frequencies = 20\n',
                         '[[objective.terms]]\nweight = 2\nmetric = { type = "PeakForce", '
                         'n_frequencies = 20 }\n\n[[objective.terms]]\nweight = 0.5\n'
                         'metric = "MountMass"\n')
    p = loads_problem(text).problem
    assert p.terms == [(2.0, PeakForce(n_frequencies=20)), (0.5, MountMass())]


@dataclasses.dataclass(frozen=True)
class ShapeFactor(ParameterMetric):
    """A user metric: D/h of one mount, relative to a reference length (a plain dataclass)."""

    mount: str = "front_vertical"
    reference: float = 0.04
    name: str = "shape_factor"
    unit: str = ""
    field_units = {"reference": ("m", "mm")}        # class attribute, not a field

    def _value(self, P):
        return P[f"mounts.{self.mount}.D"] / P[f"mounts.{self.mount}.h"] * self.reference / 0.04


def test_user_metrics_by_class_name_or_import_path():
    p = dataclasses.replace(small_python_problem(), constraints=[
        at_most(ShapeFactor(mount="rear_vertical", reference=0.05), 2.0)])
    text = dump_problem(p)
    assert 'type = "ShapeFactor"' in text and 'reference = "50 mm"' in text
    assert problems_equal(loads_problem(text).problem, p)
    explicit = SMALL.replace('metric = "StaticSag"',
                             'metric = "mountopt.metrics.closed_form:StaticSag"')
    assert problems_equal(loads_problem(explicit).problem, small_python_problem())
    with pytest.raises(ConfigError, match="cannot import") as err:
        loads_problem(SMALL.replace('metric = "StaticSag"', 'metric = "nowhere:Thing"'))
    assert err.value.key == "constraints[0].metric.type"


def test_not_representable_problems_say_why():
    p = dataclasses.replace(small_python_problem(), constraints=[
        at_most(ParameterExpression(lambda P: P["mounts.front_vertical.D"], name="d"), 0.05)])
    with pytest.raises(NotRepresentable, match="function"):
        dump_problem(p)
    with pytest.raises(NotRepresentable, match="warm_start"):
        dump_problem(small_python_problem(), {"warm_start": object()})


RUN_TIME = """
[solver.fixed]
m_p = "130 kg"
"mounts.*.material.rho" = "1.2 g/cm^3"

[solver.limits]
static_sag = "5.5 mm"
ride_comfort = 1.1
"""


def test_fixed_and_limits_of_the_solver_section():
    spec = loads_problem(SMALL + RUN_TIME)
    fixed, limits = spec.solve_options["fixed"], spec.solve_options["limits"]
    assert fixed == pytest.approx({"m_p": 130.0, "mounts.*.material.rho": 1200.0}, rel=1e-15)
    assert limits == pytest.approx({"static_sag": 0.0055, "ride_comfort": 1.1}, rel=1e-15)
    again = loads_problem(dump_problem(spec.problem, spec.solve_options))
    assert again.solve_options == spec.solve_options         # exact
    r = spec.solve(quiet=True)
    assert r.success and r.vehicle_before.m_p == 130.0
    assert r.fixed["mounts.rear_horizontal.material.rho"] == fixed["mounts.*.material.rho"]
    assert r.limits == limits
    dotted = loads_problem(SMALL + '\n[solver.fixed]\nmounts.front_vertical.h = "41 mm"\n')
    assert dotted.solve_options["fixed"] == {"mounts.front_vertical.h": 0.041}


@pytest.mark.parametrize("old,new,key,match", [
    ('m_p = "130 kg"', '"mounts.front_vertical.material.E0" = "5 MPa"',
     'solver.fixed."mounts.front_vertical.material.E0"', "driven by the design variable"),
    ('m_p = "130 kg"', 'm_p = "130 m"', 'solver.fixed."m_p"', "dimension"),
    ('m_p = "130 kg"', 'm_pp = "130 kg"', 'solver.fixed."m_pp"', "matches no parameter"),
    ('m_p = "130 kg"', 'm_p = "-1 kg"', 'solver.fixed."m_p"', "m_p must be > 0"),
    ('static_sag = "5.5 mm"', 'sag = "5.5 mm"', 'solver.limits."sag"', "unknown constraint"),
    ('static_sag = "5.5 mm"', 'static_sag = "5.5 kg"', 'solver.limits."static_sag"',
     "dimension"),
])
def test_bad_fixed_and_limits_name_the_entry(old, new, key, match):
    text = (SMALL + RUN_TIME).replace(old, new)
    with pytest.raises(ConfigError, match=match) as err:
        loads_problem(text)
    assert err.value.key == key and err.value.line == line_of(text, new)


# --------------------------------------------------------------------------- units

def _value_of(text: str, getter):
    return getter(loads_problem(text).problem)


UNIT_CASES = [   # (field, snippet in SMALL, replacement equal in SI, getter)
    ("variables.lower", 'lower = "2 MPa"', 'lower = "2e6 Pa"',
     lambda p: p.variables[0].lower),
    ("variables.upper", 'upper = "400 mm"', 'upper = "0.4 m"', lambda p: p.variables[1].upper),
    ("variables.initial", 'upper = "15 MPa"', 'upper = "15 MPa"\ninitial = "6000 kPa"',
     lambda p: p.variables[0].initial),
    ("variables.scale", 'upper = "15 MPa"', 'upper = "15 MPa"\nscale = "1 MPa"',
     lambda p: p.variables[0].scale),
    ("PeakForce.band", 'band = ["1 kHz", "5 kHz"]', "band = [1000, 5000.0]",
     lambda p: p.objective.band),
    ("PeakForce.speed", "n_frequencies = 20\n", 'n_frequencies = 20\nspeed = "72 km/h"\n',
     lambda p: p.objective.speed),
    ("RideComfort.speeds", 'speeds = "20 m/s"', 'speeds = ["36 km/h", 20]',
     lambda p: p.constraints[2].metric.speeds),
    ("RideComfort.seat_x", "n_frequencies = 32", 'n_frequencies = 32, seat_x = "100 mm"',
     lambda p: p.constraints[2].metric.seat_x),
    ("RideComfort.band", "n_frequencies = 32", 'n_frequencies = 32, band = ["500 mHz", "80 Hz"]',
     lambda p: p.constraints[2].metric.band),
    ("RideComfort.road", 'road = "average"', 'road = "64e-6 m^3"',
     lambda p: p.constraints[2].metric.road),
    ("StaticSag.point", 'metric = "StaticSag"',
     'metric = { type = "StaticSag", point = ["0.1 m", "-20 mm"], gravity = "9.81 m/s^2" }',
     lambda p: (*p.constraints[0].metric.point, p.constraints[0].metric.gravity)),
    ("MountSystemModeBounds.f_min", 'f_min = "5 Hz"', 'f_min = "0.005 kHz"',
     lambda p: p.constraints[1].f_min),
    ("at_most.upper", 'upper = "5 mm"', 'upper = "0.5 cm"', lambda p: p.constraints[0].upper),
]
EXPECTED = {"variables.lower": 2e6, "variables.upper": 0.4, "variables.initial": 6e6,
            "variables.scale": 1e6, "PeakForce.band": (1000.0, 5000.0), "PeakForce.speed": 20.0,
            "RideComfort.speeds": (10.0, 20.0), "RideComfort.seat_x": 0.1,
            "RideComfort.band": (0.5, 80.0), "RideComfort.road": 64e-6,
            "StaticSag.point": (0.1, -0.02, 9.81), "MountSystemModeBounds.f_min": 5.0,
            "at_most.upper": 0.005}


@pytest.mark.parametrize("case", UNIT_CASES, ids=[c[0] for c in UNIT_CASES])
def test_units_of_every_field(case):
    name, old, new, get = case
    assert SMALL.count(old) == 1
    got = _value_of(SMALL.replace(old, new), get)
    assert got == pytest.approx(EXPECTED[name], rel=1e-15)


@pytest.mark.parametrize("old,new,key", [
    ('lower = "2 MPa"', 'lower = "2 mm"', "variables[0].lower"),
    ('band = ["1 kHz", "5 kHz"]', 'band = ["1 kHz", "5 kg"]', "objective.band"),
    ("n_frequencies = 20\n", 'n_frequencies = 20\nspeed = "20 s"\n', "objective.speed"),
    ('speeds = "20 m/s"', 'speeds = "20 m"', "constraints[2].metric.speeds"),
    ('f_min = "5 Hz"', 'f_min = "5 m"', "constraints[1].f_min"),
    ('upper = "5 mm"', 'upper = "5 kg"', "constraints[0].upper"),
    ("fraction = 0.05", 'fraction = "5 mm"', "constraints[2].fraction"),
    ('upper = "400 mm"', 'upper = "400 MPa"', "variables[1].upper"),
])
def test_wrong_units_name_the_key_and_line(old, new, key):
    text = SMALL.replace(old, new)
    with pytest.raises(ConfigError) as err:
        loads_problem(text, "p.toml")
    assert err.value.key == key
    assert err.value.line == line_of(text, new.splitlines()[-1])
    assert "dimension" in err.value.reason and str(err.value).startswith("p.toml:")


def test_percent_and_relative_fractions():
    text = SMALL.replace("fraction = 0.05", 'fraction = "5 %"')
    assert loads_problem(text).problem.constraints[2].upper == pytest.approx(1.05)


# --------------------------------------------------------------------------- malformed files

MALFORMED = [   # (what, old, new, key, snippet of the blamed line or None)
    ("unknown top key", 'mount_model = "spring"', 'mount_model = "spring"\nsovler = 1',
     "sovler", "sovler"),
    ("unknown variable key", 'name = "E0"', 'name = "E0"\nlowr = 1', "variables[0].lowr",
     "lowr"),
    ("missing field", 'lower = "250 mm"\n', "", "variables[1].lower", None),
    ("lower > upper", 'lower = "250 mm"', 'lower = "500 mm"', "variables[1].lower",
     'lower = "500 mm"'),
    ("initial outside", 'upper = "15 MPa"', 'upper = "15 MPa"\ninitial = "20 MPa"',
     "variables[0].initial", 'initial = "20 MPa"'),
    ("unknown path", 'path = "mounts.*.material.E0"', 'path = "mounts.*.material.E00"',
     "variables[0].path", "E00"),
    ("unknown mount", 'mount = "front_vertical"', 'mount = "front_vertica"',
     "variables[1].position.mount", "front_vertica"),
    ("bad axis", 'axis = "x"', 'axis = "z"', "variables[1].position.axis", 'axis = "z"'),
    ("position and scale", 'upper = "400 mm"', 'upper = "400 mm"\nscale = "log"',
     "variables[1].scale", 'scale = "log"'),
    ("bad scale", 'upper = "15 MPa"', 'upper = "15 MPa"\nscale = "logarithmic"',
     "variables[0].scale", "logarithmic"),
    ("unknown metric type", 'type = "PeakForce"', 'type = "PeakForces"', "objective.type",
     "PeakForces"),
    ("unknown metric field", "n_frequencies = 20", "n_frequency = 20",
     "objective.n_frequency", "n_frequency = 20"),
    ("bad metric value", "n_frequencies = 20", "n_frequencies = 1", "objective.n_frequencies",
     "n_frequencies = 1"),
    ("wrong value type", "n_frequencies = 20", 'n_frequencies = "20"',
     "objective.n_frequencies", 'n_frequencies = "20"'),
    ("bad excitation", "n_frequencies = 20", 'n_frequencies = 20\nexcitation = "road2"',
     "objective.excitation", "road2"),
    ("unknown constraint type", 'type = "at_most"', 'type = "at_mots"', "constraints[0].type",
     "at_mots"),
    ("missing constraint bound", 'upper = "5 mm"\n', "", "constraints[0].upper", None),
    ("unknown metric in constraint", 'metric = "StaticSag"', 'metric = "StaticSagg"',
     "constraints[0].metric.type", "StaticSagg"),
    ("bad road", 'road = "average"', 'road = "bumpy"', "constraints[2].metric.road", "bumpy"),
    ("bad mode bounds", 'f_max = "14 Hz"', 'f_max = "4 Hz"', "constraints[1].f_min",
     'f_min = "5 Hz"'),
    ("unknown IPOPT option", "max_iter = 100", "max_itr = 100", "solver.ipopt.max_itr",
     "max_itr"),
    ("unknown solver key", "jit = false", "jit = false\nrefin = true", "solver.refin", "refin"),
    ("bad jit", "jit = false", 'jit = "yes"', "solver.jit", 'jit = "yes"'),
    ("unknown preset", 'vehicle = "paper_2025"', 'vehicle = "paper_2026"', "vehicle",
     "paper_2026"),
    ("missing vehicle file", 'vehicle = "paper_2025"', 'vehicle = "nowhere/bike.toml"',
     "vehicle", "nowhere"),
    ("bad mount model", 'mount_model = "spring"', 'mount_model = "springs"', "mount_model",
     "springs"),
    ("bad n_elements", "n_elements = 0", "n_elements = -1", "n_elements", "n_elements = -1"),
    ("invalid TOML", "n_elements = 0", "n_elements = = 0", None, "n_elements = = 0"),
]


@pytest.mark.parametrize("case", MALFORMED, ids=[c[0] for c in MALFORMED])
def test_malformed_files_name_the_key_and_line(case):
    _, old, new, key, snippet = case
    assert SMALL.count(old) == 1
    text = SMALL.replace(old, new)
    with pytest.raises(ConfigError) as err:
        loads_problem(text, "bad.toml")
    assert err.value.key == key, str(err.value)
    if snippet is not None:
        assert err.value.line == line_of(text, snippet), str(err.value)
    else:                      # a missing key: the line of its table
        assert err.value.line is not None
    assert "\n" not in str(err.value)


def test_errors_inside_an_inline_vehicle_and_a_combination():
    p, _ = rich_problem()
    text = dump_problem(p)
    bad = re.sub(r'D = "40 mm"', 'D = "40 kg"', text, count=1)
    with pytest.raises(ConfigError) as err:
        loads_problem(bad)
    assert err.value.key == "vehicle.mounts[0].D"
    assert err.value.line == next(i + 1 for i, ln in enumerate(bad.splitlines())
                                  if '"40 kg"' in ln)
    bad = text.replace('"mounts.rear_vertical.on_powertrain.x" = -1.0',
                       '"mounts.rear_vertical.on_powertrain.z" = -1.0')
    with pytest.raises(ConfigError, match="unknown parameter path") as err:
        loads_problem(bad)
    assert err.value.key == "constraints[1].metric.coefficients"


# --------------------------------------------------------------------------- CLI

def test_cli_runs_a_problem_file_and_writes_result_json(tmp_path, capsys):
    from mountopt.io import load_result
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    out = tmp_path / "out"
    code = main(["optimize", str(path), "--quiet", "--no-jit", "--out", str(out)])
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert "small: SUCCESS" in printed and "-> OK" in printed
    saved = load_result(out / "result.json")
    assert saved.success and problems_equal(saved.problem, small_python_problem())
    assert (out / "small_before_after.png").stat().st_size > 10_000
    assert saved.options["max_iter"] == 100                   # the file's [solver.ipopt]


def test_cli_vehicle_and_max_iter_override_the_file(tmp_path, capsys):
    from mountopt.io import load_result
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    bike = dataclasses.replace(paper_2025(), m_p=120.0)
    save_vehicle(bike, tmp_path / "bike.toml")
    code = main(["optimize", "--vehicle", str(tmp_path / "bike.toml"), str(path), "--quiet",
                 "--no-jit", "--max-iter", "2", "--out", str(tmp_path)])
    assert code == 1 and "FAILED (Maximum_Iterations_Exceeded" in capsys.readouterr().out
    saved = load_result(tmp_path / "result.json")
    assert saved.vehicle_before == bike and saved.options["max_iter"] == 2


def test_cli_bad_file_exits_2_with_one_line(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(SMALL.replace('type = "PeakForce"', 'type = "PeakForse"'))
    code = main(["optimize", str(path), "--quiet", "--no-jit"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1
    assert err.startswith("mountopt optimize: error: ") and "objective.type" in err
    line = line_of(SMALL, 'type = "PeakForce"')
    assert f"bad.toml:{line}: objective.type: unknown metric type" in err
    assert main(["optimize", str(tmp_path / "missing.toml")]) == 2
    assert "no problem file" in capsys.readouterr().err
