"""Gymnasium environments: ``lfo/Slide2D-v1`` (2-D simulator) and ``lfo/Slide3D-v1`` (MuJoCo).

Importing :mod:`lfo.envs` registers them; ``gymnasium.make("lfo/Slide2D-v1", action="around")``.
v1 reads progress once the scene has come to rest (:mod:`lfo.envs.slide2d_v1` says why); the v0
ids stay registered, unchanged, so earlier results can be reproduced.
Truncation is ``TimeLimit``'s job (``max_episode_steps`` below), as in Gymnasium's own envs.

``lfo/Slide2DStatic-v1`` is ``lfo/Slide2D-v1`` seen from the static cube
(:mod:`lfo.envs.static_frame`: the policies' observation and moves, truncated after
``max_moves``); ``gymnasium.make_vec("lfo/Slide2DStatic-v1", num_envs=64,
vectorization_mode="vector_entry_point")`` steps many of it with one model call a step
(:mod:`lfo.envs.slide2d_vector`).
"""

from gymnasium.envs.registration import register, registry

_ENVS = {
    "lfo/Slide2D-v0": "lfo.envs.slide2d_v0:Slide2DEnv",
    "lfo/Slide2D-v1": "lfo.envs.slide2d_v1:Slide2DEnv",
    "lfo/Slide3D-v0": "lfo.envs.slide3d_v0:Slide3DEnv",
    "lfo/Slide3D-v1": "lfo.envs.slide3d_v1:Slide3DEnv",
}
for _id, _entry in _ENVS.items():
    if _id not in registry:
        register(id=_id, entry_point=_entry, max_episode_steps=20)

if "lfo/Slide2DStatic-v1" not in registry:
    register(id="lfo/Slide2DStatic-v1", entry_point="lfo.envs.static_frame:make_static",
             vector_entry_point="lfo.envs.slide2d_vector:Slide2DVectorEnv")
