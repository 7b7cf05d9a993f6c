"""Task planning: Fast Downward backends in a worker process, plan validation, diagnosis,
step-by-step simulation and the effect check used by plan execution."""

from .codes import FDExitCode, WorkerStatus
from .diagnosis import Diagnosis, Finding, FindingCode, Fix, FixKind, diagnose
from .planner import Outcome, Planner, PlanResult
from .simulate import EffectCheck, Simulation, check_effects, simulate
from .validate import PlanCheck, physical_problems, validate_plan

__all__ = [
    "FDExitCode",
    "WorkerStatus",
    "Diagnosis",
    "Finding",
    "FindingCode",
    "Fix",
    "FixKind",
    "diagnose",
    "Outcome",
    "PlanResult",
    "Planner",
    "EffectCheck",
    "Simulation",
    "check_effects",
    "simulate",
    "PlanCheck",
    "physical_problems",
    "validate_plan",
]
