"""A policy acts closed-loop in lfo/Slide3D-v1: each move is chosen from the pose physics reached."""

import numpy as np
import pytest

from lfo import agents
from lfo.envs import static_frame as frame
from lfo.envs.slide3d_v1 import Slide3DEnv
from lfo.evaluate.rules import RuleProgress
from lfo.sim2d import Sim2D, random_layouts


def test_static_frame_sees_the_physics_poses():
    env = frame.StaticFrame(Slide3DEnv(action="closer"), max_moves=2)
    lay = random_layouts(1, 4)[0]
    obs, _ = env.reset(options={"layout": lay})
    obs, _, term, trunc, info = env.step(np.array([0.0, -0.6, 0.0]))  # straight at B, stopping short
    base = env.unwrapped
    assert info["ok"] and not term and not trunc
    m = base.moving
    poses = base.scene.block_poses()[[m, 1 - m]][None]
    start = base.start[[m, 1 - m]][None]
    want = frame.observe(poses, start, [base._progress], [1], 2, [env._swept], base.sim.table.extent,
                         base.sim.block_size, [False])[0]
    np.testing.assert_allclose(obs, want, atol=1e-6)
    assert base.steps[-1].to == pytest.approx(info["reached"])  # the step is where physics left the cube
    *_, trunc = env.step(np.array([0.0, -0.6, 0.0]))[:4]
    assert trunc  # two moves made
    env.close()


@pytest.mark.slow
def test_a_trained_policy_performs_in_physics():
    model, sim = RuleProgress("closer"), Sim2D()
    agent = agents.make("actor_critic_discrete", batch=8, max_moves=3, warm_start=False, seed=0)
    agent.fit(model, sim, max_updates=3)
    lay = random_layouts(1, 6)[0]
    d = agent.perform_in_physics(lay, model, sim.table)
    assert d.sim == "3d" and d.planner == "actor-critic-discrete" and d.frames is not None
    assert 1 <= len(d.steps) <= 3 and len(d.frames) > len(d.steps)


def test_refuse_contact_refuses_a_slide_through_the_other_cube():
    """With refuse_contact the 3-D env keeps the 2-D simulator's rule; without it the cubes collide."""
    sim = Sim2D()
    for lay in random_layouts(20, 9):  # the first layout whose slide straight through B ends on the table
        blocks = np.asarray(lay.blocks, float)
        m = lay.moving
        u = (blocks[1 - m, :2] - blocks[m, :2]) / np.hypot(*(blocks[1 - m, :2] - blocks[m, :2]))
        through = np.array([*(blocks[1 - m, :2] + 2.0 * sim.block_size * u), blocks[m, 2]])
        if sim.table.contains(through[None], margin=0.1)[0]:
            break
    for refuse, ok in ((True, False), (False, True)):
        env = Slide3DEnv(action="past", refuse_contact=refuse)
        env.reset(options={"layout": lay})
        *_, info = env.step_to(through)
        assert info["ok"] is ok
        assert (info["pushed"] > 0.01) is ok  # refused: nothing moved; performed: B was pushed
        env.close()
