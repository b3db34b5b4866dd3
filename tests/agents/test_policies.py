"""The policy-gradient agents: they learn, they warm-start from takes, they save, reload and resume."""

import math

import numpy as np
import pytest

from lfo import agents
from lfo.agents.policy import load_saved_policy, save_policy
from lfo.agents.warm_start import clone_takes, path_corners, take_moves
from lfo.envs import static_frame as frame
from lfo.evaluate.rules import RuleProgress
from lfo.sim2d import Sim2D, random_layouts
from lfo.utils.errors import InputError
from tests.helpers.handmade import make_demos

POLICIES = ["reinforce_discrete", "actor_critic_discrete", "reinforce_continuous", "actor_critic_continuous"]
LAYOUTS = random_layouts(6, 99)


@pytest.mark.parametrize("name", POLICIES)
def test_short_training_against_the_rule_reward_raises_the_return(name):
    model, sim = RuleProgress("closer"), Sim2D()
    agent = agents.make(name, batch=16, max_moves=3, warm_start=False, lr=3e-3, seed=0)
    curve = agent.fit(model, sim, seconds=120, max_updates=60)
    assert len(curve) == 60 and curve[-1]["episodes"] == 60 * 16
    r = np.array([c["return"] for c in curve])
    assert r[-10:].mean() > r[:10].mean() + 0.05, r


def test_a_saved_policy_reloads_and_acts_identically(tmp_path):
    model, sim = RuleProgress("past"), Sim2D()
    agent = agents.make("actor_critic_continuous", batch=8, max_moves=4, hidden=32, warm_start=False, seed=1)
    agent.fit(model, sim, max_updates=5)
    save_policy(agent, tmp_path, "actor_critic_continuous")
    again = load_saved_policy("actor_critic_continuous", tmp_path / "actor_critic_continuous.pt", {}, sim)
    assert again.hidden == 32 and again.max_moves == 4  # the saved shape wins over the class defaults
    a = agent.perform_many(LAYOUTS, model, sim)
    b = again.perform_many(LAYOUTS, model, sim)
    assert [[s.to for s in d.steps] for d in a] == [[s.to for s in d.steps] for d in b]
    assert all(d.planner == "actor-critic-continuous" and d.steps for d in a)


def test_an_untrained_policy_agent_refuses_to_perform():
    with pytest.raises(InputError, match="no trained policy"):
        agents.make("reinforce_discrete").perform(LAYOUTS[0], RuleProgress("closer"), Sim2D(), None)


def test_training_resumes_from_its_checkpoint_as_if_never_stopped(tmp_path):
    model, sim = RuleProgress("closer"), Sim2D()
    kw = dict(batch=8, max_moves=3, warm_start=False, curriculum=0.0, seed=2)  # no schedule to differ
    whole = agents.make("reinforce_continuous", **kw)
    whole.fit(model, sim, max_updates=8)
    part = agents.make("reinforce_continuous", **kw)
    part.fit(model, sim, max_updates=4, checkpoint=tmp_path / "p.ckpt")
    resumed = agents.make("reinforce_continuous", **kw)
    resumed.fit(model, sim, max_updates=8, checkpoint=tmp_path / "p.ckpt")
    assert [c["update"] for c in resumed.curve] == list(range(1, 9))
    assert [c["return"] for c in resumed.curve] == pytest.approx([c["return"] for c in whole.curve], abs=1e-6)
    for k, v in whole.policy.state_dict().items():
        np.testing.assert_allclose(resumed.policy.state_dict()[k].numpy(), v.numpy(), atol=1e-6)


def test_a_checkpoint_of_another_agent_is_refused(tmp_path):
    model, sim = RuleProgress("closer"), Sim2D()
    agents.make("reinforce_discrete", batch=4, max_moves=2, warm_start=False).fit(
        model, sim, max_updates=1, checkpoint=tmp_path / "c.ckpt")
    with pytest.raises(InputError, match="c.ckpt: cannot resume"):
        agents.make("reinforce_continuous", batch=4, max_moves=2).fit(model, sim, max_updates=2,
                                                                       checkpoint=tmp_path / "c.ckpt")


def test_moves_inferred_from_a_path_are_its_corners():
    bs = 0.15
    leg = np.linspace(0, 1, 30)[:, None]
    path = np.concatenate([leg * [0.6, 0.0], [0.6, 0.0] + leg[1:] * [0.0, 0.45], [0.6, 0.45] - leg[1:] * [0.3, 0.0]])
    path = path + np.random.default_rng(0).normal(0, 0.002, path.shape)  # sensor jitter
    corners = path_corners(path, 10, bs)
    assert corners == [0, 29, 58, 87]
    assert path_corners(path, 1, bs) == [0, 87]  # fewer moves allowed: the tolerance grows


@pytest.mark.parametrize("discrete", [False, True])
def test_warm_start_clones_the_takes_of_the_action_only(discrete):
    demos = make_demos(3, seed=4)
    model, sim = RuleProgress("closer"), Sim2D()
    agent = agents.make("actor_critic_discrete" if discrete else "actor_critic_continuous", seed=0)
    agent.build(sim.block_size)
    got = clone_takes(agent, demos, model, sim)
    assert got["takes"] == 3 and got["moves"] >= 3
    obs, target, scenes = take_moves(next(d for d in demos if d.action == "closer"), model, 10, sim.block_size,
                                     sim.table.extent, sim.speed)
    moves, _ = agent.act(obs)
    asked = frame.targets(moves, scenes, discrete, sim.block_size)
    # the cloned policy asks for the takes' own ends: within a block size (the grid's cells are coarser)
    err = np.hypot(*(asked[:, :2] - target[:, :2]).T) / sim.block_size
    assert np.median(err) < (1.0 if discrete else 0.5), err


def test_continuous_moves_and_their_inverse_agree():
    rng = np.random.default_rng(1)
    poses = np.array([lay.blocks for lay in random_layouts(50, 3)], float)
    a = rng.uniform(-0.95, 0.95, (50, 3))
    t = frame.targets(a, poses, False, 0.15)
    np.testing.assert_allclose(frame.action_of(t, poses, 0.15), a, atol=1e-5)
    # a0 = 0 keeps the mover's bearing seen from B; a0 = 0.25 turns it a quarter of a half turn
    a0 = frame.targets(np.array([[0.0, 0.0, 0.0], [0.25, 0.0, 0.0]]), poses[:2], False, 0.15)
    turn = frame.turned(poses[:2], np.stack([np.stack([a0[i], poses[i, 1]]) for i in range(2)]))
    np.testing.assert_allclose(turn, [0.0, math.pi / 4], atol=1e-9)


def test_discrete_cells_count_sectors_from_the_mover():
    grid_cells = 160
    poses = np.array([lay.blocks for lay in random_layouts(20, 8)], float)
    for cell in (0, 5, 47, 159):
        t = frame.targets(np.full(20, cell), poses, True, 0.15)
        assert [frame.cell_of(x, p, 0.15) for x, p in zip(t, poses)] == [cell] * 20
    # cell 0 (sector 0) lies on the mover's side of B: its bearing is within half a sector of the mover's
    t = frame.targets(np.zeros(20, int), poses, True, 0.15)
    turn = frame.turned(poses, np.stack([np.stack([t[i], poses[i, 1]]) for i in range(20)]))
    assert np.all(np.abs(turn) <= math.pi / 8 + 1e-9)
    with pytest.raises(ValueError, match="outside 0..159"):
        frame.targets(np.array([grid_cells]), poses[:1], True, 0.15)


def test_the_observation_is_the_same_wherever_the_scene_stands_on_the_table():
    """Shifted and turned together (away from the edges), a scene looks the same to the policy."""
    lay = random_layouts(1, 5)[0]
    p = np.asarray(lay.blocks, float)[None]
    a = frame.observe(p, p, [0.3], [2], 10, [0.5], (-5, -5, 5, 5), 0.15)
    th = 0.7
    rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    q = p.copy()
    q[0, :, :2] = p[0, :, :2] @ rot.T + [0.1, -0.2]
    q[0, :, 2] += th
    b = frame.observe(q, q, [0.3], [2], 10, [0.5], (-5, -5, 5, 5), 0.15)
    np.testing.assert_allclose(a, b, atol=1e-5)  # the edges are all far: their room is capped


@pytest.mark.parametrize("name", ["actor_critic_continuous", "reinforce_discrete"])
def test_a_layout_is_performed_the_same_alone_in_a_batch_and_in_a_split_set(name):
    """The moves drawn after a refusal come from each layout's own stream, not the batch's."""
    import torch

    model, sim = RuleProgress("next_to"), Sim2D()
    agent = agents.make(name, max_moves=6, seed=4)
    agent.build(sim.block_size)
    with torch.no_grad():  # a policy that aims through or into B: many refusals, then draws
        last = agent.policy.logits[-1] if agent.discrete else agent.policy.mu[-1]
        last.bias.zero_()
        if agent.discrete:
            last.bias[4 * 20] = 3.0  # the cell touching B on its far side: the slide meets B
        else:
            last.bias[1] = -3.0  # a centre one block size from B's: into it unless aligned
    layouts = random_layouts(12, 31)
    whole = agent.perform_many(layouts, model, sim)
    assert sum(not s.ok for d in whole for s in d.steps) >= 3  # refusals, so the draws matter here
    parts = agent.perform_many(layouts[:5], model, sim) + agent.perform_many(layouts[5:], model, sim, first=5)
    alone = agent.perform_many(layouts[7:8], model, sim, first=7)
    def same(a, b):  # the same moves (to float rounding: a batch's matrix products round otherwise)
        return [len(d.steps) for d in a] == [len(d.steps) for d in b] and all(
            np.allclose([s.to for s in x.steps], [s.to for s in y.steps], atol=1e-8) for x, y in zip(a, b))

    assert same(parts, whole) and same(alone, whole[7:8])
    shifted = agent.perform_many(layouts[5:], model, sim)  # the same layouts with other streams
    assert not same(shifted, whole[5:])


@pytest.mark.parametrize("discrete", [False, True])
def test_a_draw_from_noise_follows_the_policy_s_own_law(discrete):
    import torch

    agent = agents.make("reinforce_discrete" if discrete else "reinforce_continuous", seed=0)
    agent.build(0.15)
    with torch.no_grad():  # a law far from uniform, so that a wrong draw would show
        (agent.policy.logits[-1] if discrete else agent.policy.mu[-1]).bias[:3] = torch.tensor([3.0, 2.0, -1.0])
    obs = torch.as_tensor(frame.observe(*(np.array([lay.blocks for lay in LAYOUTS[:1]], float),) * 2, [0.2], [1],
                                        10, [0.0], (-0.75, -0.75, 0.75, 0.75), 0.15)).repeat(4000, 1)
    rng = np.random.default_rng(0)
    noise = torch.as_tensor(np.stack([agent.policy.noise(rng) for _ in range(4000)]), dtype=torch.float32)
    with torch.no_grad():
        drawn, sampled = agent.policy.draw(obs, noise), agent.policy.sample(obs)
    if discrete:  # the cells' frequencies agree with the softmax
        probs = agent.policy.dist(obs[:1]).probs[0].detach().numpy()
        freq = np.bincount(drawn.numpy(), minlength=len(probs)) / len(drawn)
        assert np.abs(freq - probs).max() < 0.02
    else:
        np.testing.assert_allclose(drawn.mean(0), sampled.mean(0), atol=0.03)
        np.testing.assert_allclose(drawn.std(0), sampled.std(0), rtol=0.1)
