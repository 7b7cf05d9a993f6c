"""PDDL text for the planner: writing our Domain/Problem, reading PDDL text back, plan files.

Why our own writer and reader: user names must pass :mod:`iropro_baxter.core.names` before they
reach PDDL text, the iRoPro type ``object`` must be renamed (PDDL's root type), and clients of
the jsk ``pddl_planner`` interface send PDDL fragments we must turn back into checked structures
so that every plan can be validated in Python.
"""

from .plans import PlanStep, format_ff, parse_plan
from .reader import PddlReadError, read_domain, read_problem
from .writer import PddlTask, distinct_pairs, to_pddl, write_domain, write_problem

__all__ = [
    "PddlTask",
    "distinct_pairs",
    "to_pddl",
    "write_domain",
    "write_problem",
    "PddlReadError",
    "read_domain",
    "read_problem",
    "PlanStep",
    "format_ff",
    "parse_plan",
]
