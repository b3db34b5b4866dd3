"""With a learned progress model too, the vectorised env is N single StaticFrame(Slide2D-v1) envs."""

import numpy as np

from lfo.envs.slide2d_v1 import Slide2DEnv
from lfo.envs.slide2d_vector import Slide2DVectorEnv
from lfo.envs.static_frame import StaticFrame
from lfo.sim2d import random_layouts


def test_vector_env_with_a_learned_model_equals_single_envs(tiny_progress):
    n, moves = 5, 4
    layouts = random_layouts(n, 21)
    layouts[1] = type(layouts[1])(layouts[1].blocks, 1 - layouts[1].moving)  # both blocks as movers in one batch
    vec = Slide2DVectorEnv(n, progress=tiny_progress, max_moves=moves, autoreset=False)
    singles = [StaticFrame(Slide2DEnv(progress=tiny_progress), moves) for _ in range(n)]
    obs_v, _ = vec.reset(options={"layouts": layouts})
    obs_s = np.stack([e.reset(options={"layout": lay})[0] for e, lay in zip(singles, layouts)])
    np.testing.assert_allclose(obs_v, obs_s, atol=1e-5)
    rng = np.random.default_rng(0)
    for _ in range(moves):
        acts = rng.uniform(-1, 1, (n, 3)) * [0.6, 0.8, 1.0]
        obs_v, r_v, term_v, trunc_v, info = vec.step(acts)
        out = [e.step(a) for e, a in zip(singles, acts)]
        np.testing.assert_allclose(obs_v, np.stack([o[0] for o in out]), atol=1e-5)
        np.testing.assert_allclose(r_v, [o[1] for o in out], atol=1e-5)
        assert info["ok"].tolist() == [o[4]["ok"] for o in out]
    assert vec.progress.std() > 0  # the scenes got different progress (the check compared something)
