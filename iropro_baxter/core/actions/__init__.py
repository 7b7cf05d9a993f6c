"""Actions: keyframe programs (how) and PDDL schemas (when)."""
