"""Analyses of a model: AD sensitivities, convergence in N, peaks of response curves."""

from mountopt.analysis.chain_deviation import METRICS, relative_deviation
from mountopt.analysis.convergence import ConvergenceResult, convergence, n_sequence
from mountopt.analysis.convergence_order import OrderResult, convergence_order
from mountopt.analysis.peaks import band_difference_db, peaks
from mountopt.analysis.sensitivity import SensitivityResult, elasticities, frequency_sensitivity

__all__ = ["elasticities", "SensitivityResult", "frequency_sensitivity", "convergence",
           "convergence_order",
           "ConvergenceResult", "OrderResult", "n_sequence", "relative_deviation", "METRICS",
           "peaks", "band_difference_db"]
