"""MuJoCo's warning log routed to ``build/`` instead of the current folder.

MuJoCo appends its warnings (an unstable simulation, a bad ``qvel``) to ``MUJOCO_LOG.TXT`` in
the current folder: the notebooks' folder under ``octolib run``, wherever a test or a script
happens to run otherwise. :func:`route_mujoco_log` points it at ``build/MUJOCO_LOG.TXT`` of the
project (:func:`octolib.core.paths.build_dir`) through ``mujoco.MjLogConfig``, as the snake's
Gymnasium env already did (:func:`octolib.snake.rl.route_mujoco_log`); every twin calls it
when it is built. The warnings still print to the console.
"""

from __future__ import annotations

from octolib.core import paths

LOG_NAME = "MUJOCO_LOG.TXT"


def route_mujoco_log() -> str:
    """Send MuJoCo's log to ``build/MUJOCO_LOG.TXT`` (process-wide); returns its path. Where
    ``build/`` cannot be made the setting is left as it was."""
    import mujoco  # here: importing octolib.core imports no MuJoCo

    try:
        path = str(paths.build_dir() / LOG_NAME)
    except (OSError, ValueError):
        return mujoco.MjLogConfig.get().logfile
    cfg = mujoco.MjLogConfig.get()
    if cfg.logfile != path:
        cfg.logfile = path
        cfg.set()
    return path
