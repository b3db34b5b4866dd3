"""The vectorised env is N single ``StaticFrame(Slide2D-v1)`` envs, step for step (its spec)."""

import gymnasium as gym
import numpy as np
import pytest

import lfo.envs  # noqa: F401  (registers the ids)
from lfo.envs.slide2d_v1 import Slide2DEnv
from lfo.envs.slide2d_vector import Slide2DVectorEnv
from lfo.envs.static_frame import StaticFrame
from lfo.sim2d import random_layouts


def _run_both(discrete: bool, model_action: str = "around", n: int = 6, moves: int = 5, seed: int = 3):
    layouts = random_layouts(n, seed)
    vec = Slide2DVectorEnv(n, action=model_action, discrete=discrete, max_moves=moves, autoreset=False)
    singles = [StaticFrame(Slide2DEnv(action=model_action, discrete=discrete), moves) for _ in range(n)]
    obs_v, _ = vec.reset(options={"layouts": layouts})
    obs_s = np.stack([e.reset(options={"layout": lay})[0] for e, lay in zip(singles, layouts)])
    np.testing.assert_allclose(obs_v, obs_s, atol=1e-5)
    rng = np.random.default_rng(seed)
    for _ in range(moves):
        acts = rng.integers(0, vec.single_action_space.n, n) if discrete else rng.uniform(-1, 1, (n, 3))
        obs_v, r_v, term_v, trunc_v, info = vec.step(acts)
        out = [e.step(a) for e, a in zip(singles, acts)]
        np.testing.assert_allclose(obs_v, np.stack([o[0] for o in out]), atol=1e-5)
        np.testing.assert_allclose(r_v, [o[1] for o in out], atol=1e-6)
        assert term_v.tolist() == [o[2] for o in out]
        assert trunc_v.tolist() == [o[3] for o in out]
        assert info["ok"].tolist() == [o[4]["ok"] for o in out]
    return vec, singles


@pytest.mark.parametrize("discrete", [False, True])
def test_vector_env_equals_single_envs_step_for_step(discrete):
    vec, singles = _run_both(discrete)
    assert vec.done.all()  # lock-step: every episode ended by the last move
    for i, e in enumerate(singles):
        a, b = vec.demonstration(i), e.env.demonstration()
        assert a.moving == b.moving
        np.testing.assert_allclose(a.start, b.start)
        assert [s.ok for s in a.steps] == [s.ok for s in b.steps]
        np.testing.assert_allclose([s.to for s in a.steps], [s.to for s in b.steps], atol=1e-9)


def test_ended_episode_ignores_moves_until_reset_without_autoreset():
    vec = Slide2DVectorEnv(2, action="closer", max_moves=1, autoreset=False)
    vec.reset(seed=0)
    vec.step(np.zeros((2, 3)))
    poses = vec.poses.copy()
    _, r, term, trunc, _ = vec.step(np.ones((2, 3)) * 0.3)
    assert r.tolist() == [0.0, 0.0] and not term.any() and not trunc.any()
    np.testing.assert_array_equal(vec.poses, poses)
    vec.reset(options={"reset_mask": [True, False]})
    assert vec.moves.tolist() == [0, 1]


def test_same_step_autoreset_reports_the_final_observation():
    vec = Slide2DVectorEnv(3, action="closer", max_moves=2)
    vec.reset(seed=1)
    vec.step(np.zeros((3, 3)))
    obs, _, term, trunc, info = vec.step(np.zeros((3, 3)))
    ended = term | trunc
    assert ended.all()
    assert info["_final_obs"].tolist() == ended.tolist()
    assert np.all(info["final_obs"][:, 15] == 1.0)  # moves made / max moves, at the end
    assert np.all(obs[:, 15] == 0.0) and vec.moves.tolist() == [0, 0, 0]


def test_make_vec_uses_the_vector_entry_point():
    envs = gym.make_vec("lfo/Slide2DStatic-v1", num_envs=4, vectorization_mode="vector_entry_point",
                        action="past")
    assert isinstance(envs.unwrapped, Slide2DVectorEnv)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (4, 19) and envs.single_action_space.shape == (3,)
    single = gym.make("lfo/Slide2DStatic-v1", action="past", max_moves=4)
    o, _ = single.reset(seed=0)
    assert single.observation_space.contains(o)


def test_many_scene_checks_and_frames_equal_one_scene_at_a_time():
    from lfo.sim2d import Sim2D

    sim = Sim2D()
    rng = np.random.default_rng(5)
    layouts = random_layouts(300, 11)
    poses = np.array([lay.blocks for lay in layouts], float)
    # targets near B (corridors that graze it), far off (off the table), and turned
    targets = poses[:, 1] + np.column_stack([rng.normal(0, 0.25, (300, 2)), rng.uniform(-1.5, 1.5, 300)])
    ok = sim.check_scenes(poses, 0, targets)
    one = np.array([sim.check_moves(p, 0, t[None])[0] for p, t in zip(poses, targets)])
    assert ok.tolist() == one.tolist()
    assert 0.1 < ok.mean() < 0.9  # both kinds of answer were exercised
    segs, n = sim.scene_frames(poses, 0, targets)
    for i in range(0, 300, 7):
        s1, n1 = sim.move_frames(poses[i], 0, targets[i][None])
        assert n[i] == n1[0]
        np.testing.assert_allclose(segs[i, : n[i]], s1[0, : n1[0]], atol=1e-12)
        np.testing.assert_allclose(segs[i, n[i]:], np.broadcast_to(s1[0, -1], segs[i, n[i]:].shape), atol=1e-12)
