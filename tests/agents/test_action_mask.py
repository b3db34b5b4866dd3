"""The discrete head's action mask: the cells whose slide would leave the table are never picked."""

import numpy as np
import pytest
import shapely
import torch

from lfo import agents
from lfo.agents.policy import load_saved_policy, save_policy
from lfo.core.footprints import corners
from lfo.core.layouts import Layout
from lfo.envs import static_frame as frame
from lfo.envs.slide2d_vector import Slide2DVectorEnv
from lfo.envs.slide3d_v1 import Slide3DEnv
from lfo.evaluate.rules import RuleProgress
from lfo.sim2d import Sim2D, geometry, random_layouts

SIM = Sim2D()
BS = SIM.block_size
X0, Y0, X1, Y1 = SIM.table.extent


def edge_layouts() -> list[Layout]:
    """Scenes with the mover near an edge or a corner of the table, where many cells are off it."""
    out = []
    for mover, static in (((X1 - 1.0 * BS, 0.0), (X1 - 4.0 * BS, 0.0)),
                          ((X0 + 1.2 * BS, Y1 - 1.2 * BS), (X0 + 4.0 * BS, Y1 - 3.0 * BS)),
                          ((0.0, Y0 + 0.8 * BS), (0.5 * BS, Y0 + 3.5 * BS))):
        out.append(Layout(np.array([[*mover, 0.3], [*static, -0.2]]), 0))
    return out


def poses_of(layouts) -> np.ndarray:
    return np.array([np.asarray(lay.blocks, float)[[lay.moving, 1 - lay.moving]] for lay in layouts])


def policy_that_wants(agent, cell: int):
    """A built discrete agent whose logits favour ``cell`` whatever it sees."""
    agent.build(BS)
    with torch.no_grad():
        agent.policy.logits[-1].bias.zero_()
        agent.policy.logits[-1].bias[cell] = 50.0
    return agent


def test_the_mask_keeps_exactly_the_slides_that_stay_on_the_table():
    """Checked against shapely on every frame the simulator shows, and against the simulator's rule."""
    layouts = edge_layouts() + random_layouts(3, 11)
    poses = poses_of(layouts)
    mask = frame.on_table_cells(poses, BS, SIM.table.extent)
    assert mask.shape == (len(layouts), 160)
    assert (~mask[:3]).sum(1).min() >= 20  # near the edges many cells are left out ...
    table = shapely.box(X0, Y0, X1, Y1).buffer(1e-9)
    grazing = 0
    for i, p in enumerate(poses):
        ends = frame.targets(np.arange(160), np.repeat(p[None], 160, 0), True, BS)
        legal = SIM.check_scenes(np.repeat(p[None], 160, 0), 0, ends)
        assert not np.any(legal & ~mask[i])  # a left-out cell is one the simulator refuses
        batch, lengths = SIM.scene_frames(np.repeat(p[None], 160, 0), 0, ends)
        for c in range(160):
            inside = bool(shapely.covers(table, shapely.polygons(corners(batch[c, :lengths[c], 0], BS))).all())
            if mask[i, c]:
                assert inside, (i, c)  # every frame of a kept slide is on the table
            else:
                grazing += inside  # left out though its frames stay on: a corner crossing the edge between frames
    assert grazing <= 0.1 * (~mask).sum(), grazing


def test_the_vector_env_and_the_single_env_give_the_same_mask():
    layouts = edge_layouts()
    venv = Slide2DVectorEnv(len(layouts), action="away", discrete=True, autoreset=False)
    venv.reset(options={"layouts": layouts})
    for i, lay in enumerate(layouts):
        env = frame.make_static(action="away", discrete=True)
        env.reset(options={"layout": lay})
        np.testing.assert_array_equal(env.action_masks(), venv.action_masks()[i])
    live = venv.action_masks()
    venv.done[1] = True  # an ended episode's move is ignored: its mask is not computed
    ended = venv.action_masks()
    assert ended[1].all() and not live[1].all()
    np.testing.assert_array_equal(ended[[0, 2]], live[[0, 2]])
    with pytest.raises(ValueError, match="no cells"):
        Slide2DVectorEnv(2, discrete=False).action_masks()


def test_a_masked_policy_never_picks_an_off_table_cell():
    poses = poses_of(edge_layouts())
    mask = frame.on_table_cells(poses, BS, SIM.table.extent)
    off = int(np.flatnonzero(~mask[0])[0])
    agent = policy_that_wants(agents.make("reinforce_discrete", seed=0), off)
    obs = frame.observe(poses, poses, [0.0] * 3, [0] * 3, 10, [0.0] * 3, SIM.table.extent, BS)
    free, _ = agent.act(obs)
    assert free[0] == off  # unmasked, the policy asks for it ...
    mode, _ = agent.act(obs, mask=mask)
    assert mask[np.arange(3), mode].all()
    for _ in range(20):
        drawn, _ = agent.act(obs, sample=True, mask=mask)
        assert mask[np.arange(3), drawn].all()
    o, m = torch.as_tensor(obs), torch.as_tensor(mask)
    assert torch.isfinite(agent.policy.entropy(o, m)).all()
    allowed = torch.as_tensor(drawn)
    assert torch.isfinite(agent.policy.log_prob(o, allowed, m)).all()
    assert (agent.policy.log_prob(o, torch.full((3,), off), m)[0] < -1e6).item()


@pytest.mark.parametrize("masked", [True, False])
def test_a_masked_policy_performs_without_leaving_the_table(masked):
    layouts = edge_layouts()
    mask = frame.on_table_cells(poses_of(layouts), BS, SIM.table.extent)
    off = int(np.flatnonzero(~mask[0])[0])
    agent = policy_that_wants(agents.make("actor_critic_discrete", max_moves=4, mask_off_table=masked, seed=0), off)
    demos = agent.perform_many(layouts, RuleProgress("away"), SIM)
    off_table = 0
    for lay, d in zip(layouts, demos):
        at = np.asarray(lay.blocks, float)[lay.moving]
        for s in d.steps:
            off_table += not geometry.path_on_table(at[None], np.asarray(s.to)[None], BS, SIM.table.extent)[0]
            at = np.asarray(s.to) if s.ok else at
    if masked:
        assert off_table == 0
    else:  # the same policy unmasked asks for the cell off the table (and is refused)
        assert off_table >= 1 and not demos[0].steps[0].ok


def test_training_keeps_the_masks_and_a_saved_masked_policy_reloads_and_acts_identically(tmp_path):
    model = RuleProgress("away")
    agent = agents.make("reinforce_discrete", batch=8, max_moves=3, warm_start=False, seed=3)
    agent.fit(model, SIM, max_updates=3)
    env = agent.make_vector_env(model, SIM, 8)
    ro = agent.rollout(env, seed=5)
    assert ro.mask is not None and ro.mask.shape == (*ro.u.shape, 160)
    picked = torch.gather(ro.mask, -1, ro.u.long()[..., None])[..., 0]
    assert picked[ro.alive.bool()].all()  # every sampled move was an allowed cell
    save_policy(agent, tmp_path, "reinforce_discrete")
    again = load_saved_policy("reinforce_discrete", tmp_path / "reinforce_discrete.pt", {}, SIM)
    assert again.masked
    layouts = edge_layouts() + random_layouts(5, 12)
    a, b = agent.perform_many(layouts, model, SIM), again.perform_many(layouts, model, SIM)
    assert [[s.to for s in d.steps] for d in a] == [[s.to for s in d.steps] for d in b]


def test_a_policy_saved_before_the_mask_reloads_unmasked(tmp_path):
    import json

    agent = agents.make("reinforce_discrete", seed=0)
    agent.build(BS)
    save_policy(agent, tmp_path, "reinforce_discrete")
    info = tmp_path / "reinforce_discrete.json"
    meta = json.loads(info.read_text())
    del meta["mask_off_table"]
    info.write_text(json.dumps(meta))
    assert not load_saved_policy("reinforce_discrete", tmp_path / "reinforce_discrete.pt", {}, SIM).masked


def test_in_physics_the_mask_is_read_from_the_poses_physics_reached():
    lay = edge_layouts()[0]
    env = frame.StaticFrame(Slide3DEnv(action="away", discrete=True), max_moves=3)
    try:
        env.reset(options={"layout": lay})
        env.step(0)  # one move towards the mover's side of B
        base = env.unwrapped
        m = base.moving
        reached = base.scene.block_poses()[[m, 1 - m]][None]
        np.testing.assert_array_equal(env.action_masks(), frame.on_table_cells(reached, BS, SIM.table.extent)[0])
    finally:
        env.close()
    mask = frame.on_table_cells(poses_of([lay]), BS, SIM.table.extent)
    off = int(np.flatnonzero(~mask[0])[0])
    agent = policy_that_wants(agents.make("actor_critic_discrete", max_moves=2, seed=0), off)
    d = agent.perform_in_physics(lay, RuleProgress("away"), SIM.table)
    assert d.sim == "3d" and d.steps and all(s.ok for s in d.steps)
