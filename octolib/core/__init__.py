"""Shared machinery, no robot: paths, profiles, cache, sweeps and their executors, claims and
the report, plots, headless GL, media writers, the explorer widget, the papermill runner,
the command line, notebook hygiene and statistics. Nothing here imports ``octolib.arm``,
``octolib.biped`` or ``octolib.snake``."""
