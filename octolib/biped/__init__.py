"""The underwater biped whose legs are two soft arms (Wu et al. 2022): the twin
(:mod:`~octolib.biped.twin`, built from :mod:`~octolib.biped.legs`,
:mod:`~octolib.biped.params`, :mod:`~octolib.biped.buoyancy` and :mod:`~octolib.biped.build`),
gait tables (:mod:`~octolib.biped.gait`), walking runs (:mod:`~octolib.biped.walking`) and
their measurements (:mod:`~octolib.biped.walk_metrics`), notebook 04's headline walks and
their checks (:mod:`~octolib.biped.headline_walks`, :mod:`~octolib.biped.walk_checks`), the
sand floor (:mod:`~octolib.biped.sand`, :mod:`~octolib.biped.sand_feet`), the identification
of the twin's unknowns (:mod:`~octolib.biped.identify`), the speed trials
(:mod:`~octolib.biped.speed_trials`), filming, plots, the explorer and the claims of notebooks
04-05; its sizes and manifest (:mod:`~octolib.biped.manifest`). Uses :mod:`octolib.arm`."""

from octolib.core import gl as _gl

# MuJoCo reads MUJOCO_GL when it is first imported, which this package's modules do
_gl.select_backend()
