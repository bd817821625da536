"""Studies: sweeps, Pareto fronts, multi-starts on any executor, the runnable problems
and the main job, :func:`reproduce`."""

from mountopt.studies.executors import SerialExecutor, resolve_executor, run_tasks
from mountopt.studies.model_update import ModelUpdate, update_model
from mountopt.studies.multistart import MultiStartResult, multistart, start_points
from mountopt.studies.pareto import ParetoFront, load_front, pareto_front
from mountopt.studies.reproduce import ReproduceResult, reproduce
from mountopt.studies.robust import Distribution, RobustCheck, robust_check
from mountopt.studies.runner import (
    available_problems,
    load_problem,
    problem_arguments,
    report_and_plot,
    run_problem,
    run_problem_file,
    solve_and_report,
    vehicle_argument,
)
from mountopt.studies.sweep import Evaluate, SweepResult, load_sweep, sweep, with_speed

__all__ = ["sweep", "Evaluate", "SweepResult", "load_sweep", "with_speed", "pareto_front",
           "ParetoFront", "load_front", "multistart", "MultiStartResult", "start_points",
           "run_tasks", "resolve_executor", "SerialExecutor", "reproduce", "ReproduceResult",
           "load_problem", "available_problems", "run_problem", "run_problem_file",
           "solve_and_report", "problem_arguments", "report_and_plot", "vehicle_argument",
           "robust_check", "Distribution", "RobustCheck", "update_model", "ModelUpdate"]
