"""What core needs to know about the soft arm (:class:`octolib.core.robots.Robot`)."""

from octolib.arm.sizes import SIZES
from octolib.core.robots import GymEnv, Robot

ROBOT = Robot(
    name="arm",
    title="tapered three-cable soft arm (Wu et al. 2022)",
    sizes=SIZES,
    presentation=("plots", "widgets", "claims", "posture_claims", "sizes"),
    # posture.MAX_EPISODE_STEPS (the env also ends its own episodes at task.max_steps)
    envs=(GymEnv("octolib/Posture-v0", "octolib.arm.posture:PostureEnv", 60),),
    notebooks={
        "01_calibration": {"quick": 1.8, "standard": 2.9},
        "02_data_model": {"quick": 4.2, "standard": 0.8},
        "03_dqn_posture": {"quick": 2.3, "standard": 4.1},
    },
)
