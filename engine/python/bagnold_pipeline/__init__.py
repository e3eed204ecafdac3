"""bagnold_pipeline: the generic runner behind `make reproduce` (see experiments/README.md).

    PYTHONPATH=engine/python /usr/bin/python3 -m bagnold_pipeline reproduce --profile quick

Modules: config (experiment.toml), sweep (points), executor/cache/engine (running them),
records (a point and its results; the one accessor to its output files), profiles (the HDF5
layout of depth profiles), stats (the stderr multiplier k), checks (the scalar check kinds),
profile_check and refcurves (profiles against reference curves), plotting and profile_plot
(figures), hooks (checks.py / plot.py), scorecard, runner, cli.
"""
from .errors import ConfigError
from .runner import reproduce, run_experiment

__all__ = ["ConfigError", "reproduce", "run_experiment"]
