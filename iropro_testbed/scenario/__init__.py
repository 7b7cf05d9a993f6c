"""Scenarios (``iropro run``): a user's whole session (world, teaching, problems, expectations) as a
YAML file (:mod:`.format`), played through the product's APIs (:mod:`.session`) on a private stack
(:mod:`.runner`)."""
