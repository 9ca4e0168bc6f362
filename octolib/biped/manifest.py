"""What core needs to know about the underwater biped (:class:`octolib.core.robots.Robot`)."""

from octolib.biped.sizes import SIZES
from octolib.core.robots import Robot

ROBOT = Robot(
    name="biped",
    title="underwater biped on two soft arms (Wu et al. 2022)",
    sizes=SIZES,
    depends=("arm",),  # its legs are arms: every arm module is part of its code
    presentation=(
        "plots",
        "widgets",
        "claims",
        "claims_checks",
        "claims_trials",
        "claims_identify",
        "claims_stance",
        "float_claims",
        "sizes",
    ),
    # 05: its simulated seconds x the measured CPU cost per simulated second (Euler at
    # 0.25 ms: flat 1.28, sand 0.16 sim-s per CPU-s with the contact-aware sand solve,
    # benchmarks/biped_walk.py --clock cpu; 05 walks sand at 0.3 s only at standard). 04: a
    # guess (its timestep check runs serially, now with nine firm-sand walks). Measured at
    # standard from an empty cache side by side on 2 cores with a test run beside them:
    # 04 81.9 min, 05 68.7 min. quick, alone on 2 cores: 04 8.6 min with its timestep
    # check walked serially (5.9 of them), which now walks side by side; 05 5.3 min with sand
    # at three periods (7.7 of its 9 CPU-min), now sand at 0.3 s only. The stance hold tests
    # (biped.stance) add about 0.7 CPU-min at quick and 2.5 at standard. The float, flight
    # and envelope walks (biped.float, .flight, .envelope) took 10.7 min at quick beside
    # other runs (load average 6 on 2 cores, about half a core: some 5 CPU-min); about 9 at
    # standard (CPU-min, from their simulated seconds)
    notebooks={
        "04_gait_design": {"quick": 10.0, "standard": 67.0},
        "05_speed_3sigma": {"quick": 2.0, "standard": 23.0},
    },
)
