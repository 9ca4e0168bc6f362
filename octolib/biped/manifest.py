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
    # second (Euler at 0.25 ms: flat 1.28, sand 0.31 sim-s per CPU-s, benchmarks/biped_walk.py
    # --clock cpu); measured at standard from an empty cache side by side on 2 cores: 04
    # 41.6 min, 05 37.9 min; 05 walks sand at 0.3 s only at standard
    notebooks={
        "04_gait_design": {"quick": 8.0, "standard": 30.0},
        "05_speed_3sigma": {"quick": 5.0, "standard": 20.0},
    },
)
