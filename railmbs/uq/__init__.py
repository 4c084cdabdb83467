"""Uncertainty quantification of critical speeds: uncertain builder parameters (chaospy
distributions), Monte Carlo and Latin hypercube estimates with confidence intervals, polynomial
chaos expansions with Sobol indices, Saltelli's Sobol estimator (SALib) as a cross-check. Model
evaluations of critical speeds go through the study layer (parallel, stored, resumable)."""

from .chaos import ChaosResult, chaos_with_convergence, polynomial_chaos, surrogate_minimum
from .models import CriticalSpeedModel, FunctionModel, evaluate
from .montecarlo import MonteCarloResult, monte_carlo, sample_statistics, unit_samples
from .parameters import UncertainParameter, UncertaintyError, joint, normal, parse_parameter, relative, uniform
from .run import UQ_METHODS, UQResult, UQSpec, load_uq, run_uq, uq_from_dict
from .sobol import SobolResult, saltelli_sobol

__all__ = ["UQ_METHODS", "ChaosResult", "CriticalSpeedModel", "FunctionModel", "MonteCarloResult", "SobolResult",
           "UQResult", "UQSpec", "UncertainParameter", "UncertaintyError", "chaos_with_convergence", "evaluate",
           "joint", "load_uq", "monte_carlo", "normal", "parse_parameter", "polynomial_chaos", "relative", "run_uq",
           "saltelli_sobol", "sample_statistics", "surrogate_minimum", "uniform", "unit_samples", "uq_from_dict"]
