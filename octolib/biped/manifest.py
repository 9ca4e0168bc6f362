"""What core needs to know about the underwater biped (:class:`octolib.core.robots.Robot`)."""

from octolib.biped.sizes import SIZES
from octolib.core.robots import Robot

ROBOT = Robot(
    name="biped",
    title="underwater biped on two soft arms (Wu et al. 2022)",
    sizes=SIZES,
    depends=("arm",),  # its legs are arms: every arm module is part of its code
    presentation=("plots", "widgets", "claims", "sizes"),
    # estimated from each profile's simulated seconds x the measured CPU cost per simulated
    # second (flat 0.9, sand 0.34 sim-s per CPU-s at 1 ms, benchmarks/biped_walk.py --clock cpu);
    # 05 walks sand at 0.3 s only at standard (it was 66 min with sand at all eight periods)
    notebooks={
        "04_gait_design": {"quick": 5.0, "standard": 23.0},
        "05_speed_3sigma": {"quick": 4.0, "standard": 21.0},
    },
)
