"""Task planning: Fast Downward backends in a worker process, plan validation, diagnosis,
step-by-step simulation and the effect check used by plan execution."""

from .diagnosis import Diagnosis, Finding, Fix, diagnose
from .planner import Outcome, PlanResult, Planner
from .simulate import EffectCheck, Simulation, check_effects, simulate
from .validate import PlanCheck, physical_problems, validate_plan

__all__ = ["Diagnosis", "Finding", "Fix", "diagnose", "Outcome", "PlanResult", "Planner",
           "EffectCheck", "Simulation", "check_effects", "simulate", "PlanCheck", "physical_problems",
           "validate_plan"]
