"""Gymnasium environments: ``lfo/Slide2D-v0`` (2-D simulator) and ``lfo/Slide3D-v0`` (MuJoCo).

Importing :mod:`lfo.envs` registers them; ``gymnasium.make("lfo/Slide2D-v0", action="around")``.
Truncation is ``TimeLimit``'s job (``max_episode_steps`` below), as in Gymnasium's own envs.
"""

from gymnasium.envs.registration import register, registry

if "lfo/Slide2D-v0" not in registry:
    register(id="lfo/Slide2D-v0", entry_point="lfo.envs.slide2d_v0:Slide2DEnv", max_episode_steps=20)
if "lfo/Slide3D-v0" not in registry:
    register(id="lfo/Slide3D-v0", entry_point="lfo.envs.slide3d_v0:Slide3DEnv", max_episode_steps=20)
