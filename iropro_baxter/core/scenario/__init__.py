"""Scenarios: a user's whole session (world, teaching, problems, expectations) as a YAML file."""
