"""Soft vs rigid swimming snakes (Li et al. 2023): the two MuJoCo twins
(:mod:`~octolib.snake.twin`), eqs. 5-6 from their rollouts (:mod:`~octolib.snake.metrics`),
the reference run and its energy budget (:mod:`~octolib.snake.budget`), the tow test of
their drag (:mod:`~octolib.snake.fluid`),
the gait-grid engine, ablations and sensitivity runs (:mod:`~octolib.snake.grid`), contours,
iso-speed interpolation and power ratios (:mod:`~octolib.snake.analysis`), PPO
(:mod:`~octolib.snake.rl`), filming, plots, the explorer and the claims of notebook 06
(:mod:`~octolib.snake.claims_grid`, :mod:`~octolib.snake.claims_sensitivity`,
:mod:`~octolib.snake.claims_twin`, :mod:`~octolib.snake.claims_ppo`,
:mod:`~octolib.snake.claims_segment`). Imports neither arm nor biped."""

from octolib.core import gl as _gl

# MuJoCo reads MUJOCO_GL when it is first imported, which this package's modules do
_gl.select_backend()
