"""Files: vehicle files and problem files in TOML with units, result archives, tables,
measured FRFs (UFF dataset 58, CSV)."""

from mountopt.io.archive import (
    FORMAT_VERSION,
    SavedResult,
    load_json,
    load_result,
    save_json,
    save_result,
    version_metadata,
)
from mountopt.io.problem_file import (
    ProblemSpec,
    find_problem_file,
    is_problem_file,
    load_problem_file,
    loads_problem,
    problems_equal,
    shipped_problem_files,
)
from mountopt.io.problem_writer import dump_problem, save_problem_file
from mountopt.io.tables import load_table, save_table
from mountopt.io.vehicle_file import (
    dump_vehicle,
    load_vehicle,
    loads_vehicle,
    preset_path,
    save_vehicle,
)
from mountopt.physics.measured_frf import SYNTHETIC, MeasuredFRF, check_measured, read_frf

__all__ = ["load_vehicle", "loads_vehicle", "dump_vehicle", "save_vehicle", "preset_path",
           "ProblemSpec", "load_problem_file", "loads_problem", "dump_problem",
           "save_problem_file", "problems_equal", "shipped_problem_files", "find_problem_file",
           "is_problem_file", "SavedResult", "save_result", "load_result", "save_table",
           "load_table", "MeasuredFRF", "read_frf", "check_measured", "SYNTHETIC", "save_json",
           "load_json", "version_metadata", "FORMAT_VERSION"]
