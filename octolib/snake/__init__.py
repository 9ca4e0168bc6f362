"""Soft vs rigid swimming snakes (Li et al. 2023): the two MuJoCo twins
(:mod:`~octolib.snake.twin`), the gait-grid engine (:mod:`~octolib.snake.grid`), contours and
power ratios (:mod:`~octolib.snake.analysis`), PPO (:mod:`~octolib.snake.rl`), filming, plots,
the explorer and the claims of notebook 06. Imports neither arm nor biped."""
