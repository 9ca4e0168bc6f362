"""What core needs to know about the swimming snakes (:class:`octolib.core.robots.Robot`)."""

from octolib.core.robots import GymEnv, Robot
from octolib.snake.sizes import SIZES

ROBOT = Robot(
    name="snake",
    title="soft vs rigid swimming snakes (Li et al. 2023)",
    sizes=SIZES,
    presentation=(
        "plots",
        "widgets",
        "claims_grid",
        "claims_sensitivity",
        "claims_twin",
        "claims_ppo",
        "claims_segment",
        "summary",
        "sizes",
    ),
    # Swimmer-v5's 1,000 steps: octolib.snake.rl.MAX_EPISODE_STEPS (a test keeps them equal).
    # v2 has the paper's rewards with E per control step; v1 its physics-step average; v0
    # keeps the old rewards for old scripts.
    envs=(
        GymEnv("octolib/SnakeSwim-v2", "octolib.snake.rl:SnakeSwimEnv", 1000),
        GymEnv("octolib/SnakeSwim-v1", "octolib.snake.rl:make_v1", 1000),
        GymEnv("octolib/SnakeSwim-v0", "octolib.snake.rl:make_v0", 1000),
    ),
    # measured: quick 7.1 min, standard 51.8 min from an empty cache beside the full-grid
    # record, both on 2 cores shared with other runs (load average 4-5)
    notebooks={"06_soft_vs_rigid_energy": {"quick": 7.0, "standard": 50.0}},
    # a gait's V and P are decided by the twin, its fluid, eqs. 5-6 from the rollouts and the
    # grid's engine: the grid sweeps (and the paper-grid record,
    # octolib.snake.paper_grid.twin_version) are keyed on these alone, so editing the
    # analysis, convergence, sensitivity or energy-budget code keeps them
    scopes={"grid": ("twin", "fluid", "metrics", "grid")},
)
