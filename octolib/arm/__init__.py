"""The tapered three-cable soft arm (Wu et al. 2022): servo pulse to cable pull
(:mod:`~octolib.arm.servo`), the MuJoCo twin (:mod:`~octolib.arm.twin`), the stereo image
chain (the rig and board :mod:`~octolib.arm.stereo_board`, images
:mod:`~octolib.arm.stereo_images`, calibration :mod:`~octolib.arm.stereo_calib`, markers and
SGBM :mod:`~octolib.arm.stereo_measure`, the lab's folder :mod:`~octolib.arm.stereo_session`)
and its rendered rig (:mod:`~octolib.arm.stereo_rig`),
the measured dataset (:mod:`~octolib.arm.dataset`), the PCC baseline and the MLP
(:mod:`~octolib.arm.pcc`, :mod:`~octolib.arm.forward_model`, :mod:`~octolib.arm.models`),
posture control (the environment :mod:`~octolib.arm.posture`; the target pool, plants,
controllers, episodes and statistics, lattice oracle, comparisons and DQN training in
:mod:`~octolib.arm.posture_pool`, :mod:`~octolib.arm.posture_plants`,
:mod:`~octolib.arm.posture_controllers`, :mod:`~octolib.arm.posture_episodes`,
:mod:`~octolib.arm.posture_oracle`, :mod:`~octolib.arm.posture_compare`,
:mod:`~octolib.arm.posture_dqn`), plots, the explorer and the claims of notebooks 01-03."""

from octolib.core import gl as _gl

# MuJoCo reads MUJOCO_GL when it is first imported, which this package's modules do
_gl.select_backend()
