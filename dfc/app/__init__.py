"""Orchestration on top of every stage: a run as the CLI, the sweeps and the live view start it (``job``)."""
