"""Shared machinery, no robot: paths, profiles, the robots' registry, the cache and its code
hash, sweeps and their executors, claims and the report, plots, headless GL, fluids, media
writers, the explorer widget, the papermill runner, the command line, notebook hygiene and
statistics. Nothing here imports ``octolib.arm``, ``octolib.biped`` or ``octolib.snake`` by
name: :mod:`octolib.core.robots` finds the robots by their manifests. Importing any of it
changes no setting (no OpenGL backend, no Gymnasium, no matplotlib style)."""
