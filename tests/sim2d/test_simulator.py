import numpy as np
import pytest

from lfo.core.demonstration import Demonstration, Step, interpolate_steps
from lfo.core.layouts import Layout
from lfo.sim2d import Sim2D, Table, geometry, measure_speed, random_layouts

BS = 0.1524


@pytest.fixture
def sim():
    return Sim2D(Table(), speed=0.3)


def test_legal_move_is_performed_and_recorded(sim):
    poses = np.array([[-0.4, 0.0, 0.0], [0.2, 0.0, 0.0]])
    new, step = sim.apply(poses, 0, [-0.4, 0.4, 0.2])
    assert step.ok and np.allclose(new[0], [-0.4, 0.4, 0.2]) and np.allclose(new[1], poses[1])


def test_move_through_the_other_block_is_refused_and_not_performed(sim):
    poses = np.array([[-0.4, 0.0, 0.0], [0.0, 0.0, 0.0]])
    new, step = sim.apply(poses, 0, [0.4, 0.0, 0.0])
    assert not step.ok
    assert np.array_equal(new, poses)
    d = sim.demonstration(poses, 0, [step])
    assert len(d.poses()) == 1  # a refused step adds no frames
    assert d.to_json()["steps"][0]["ok"] is False


def test_overlapping_target_refused(sim):
    poses = np.array([[-0.4, 0.0, 0.0], [0.0, 0.0, 0.0]])
    assert not sim.legal(poses, 0, [0.05, 0.05, 0.0])


def test_off_table_refused(sim):
    poses = np.array([[-0.4, 0.0, 0.0], [0.3, 0.3, 0.0]])
    assert not sim.legal(poses, 0, [-0.75, 0.0, 0.0])
    assert sim.legal(poses, 0, [-0.6, 0.0, 0.0])


def test_check_moves_vectorised_matches_single(sim):
    rng = np.random.default_rng(0)
    poses = np.array([[-0.2, 0.1, 0.3], [0.1, -0.05, -0.2]])
    targets = np.column_stack([rng.uniform(-0.8, 0.8, (400, 2)), rng.uniform(-0.8, 0.8, 400)])
    ok = sim.check_moves(poses, 0, targets)
    assert 0.1 < ok.mean() < 0.95
    assert all(ok[i] == sim.legal(poses, 0, targets[i]) for i in range(0, 400, 7))


def test_move_frames_equal_interpolate_steps(sim):
    poses = np.array([[-0.4, 0.1, 0.1], [0.3, 0.0, 0.0]])
    targets = np.array([[-0.1, 0.4, -0.6], [-0.4, -0.3, 0.5], [-0.39, 0.1, 0.1]])
    segs, n = sim.move_frames(poses, 0, targets)
    assert segs.shape[0] == 3 and segs.shape[1] == n.max()
    for i, t in enumerate(targets):
        ref = interpolate_steps(poses, [Step(0, tuple(t))], fps=sim.fps, speed=sim.speed)[1:]
        assert len(ref) == n[i]
        assert np.allclose(segs[i, : n[i]], ref)
        assert np.allclose(segs[i, n[i]:], ref[-1])  # padding rests at the target


def test_frames_at_speed_and_rate():
    sim = Sim2D(Table(), speed=0.3, fps=30)
    poses = np.array([[-0.3, 0.0, 0.0], [0.3, 0.4, 0.0]])
    _, n = sim.move_frames(poses, 0, np.array([[0.0, 0.0, 0.0]]))
    assert n[0] == 30  # 0.3 m at 0.3 m/s = 1 s = 30 frames


def test_measure_speed_recovers_the_performers_speed():
    demos = []
    for v in (0.2, 0.25, 0.3):
        t = np.arange(60) / 30
        frames = np.zeros((90, 2, 3))
        frames[:, 1] = [0.4, 0.4, 0]
        frames[15:75, 0, 0] = v * t  # pause, slide at v, pause
        frames[75:, 0, 0] = frames[74, 0, 0]
        demos.append(Demonstration(start=frames[0], frames=frames))
    assert measure_speed(demos) == pytest.approx(0.25, rel=1e-6)
    assert measure_speed([]) > 0


def test_random_layouts_deterministic_and_valid():
    a, b = random_layouts(20, 5), random_layouts(20, 5)
    assert all(np.array_equal(x.blocks, y.blocks) for x, y in zip(a, b))
    assert not np.array_equal(a[0].blocks, random_layouts(1, 6)[0].blocks)
    t = Table()
    for lay in a:
        assert isinstance(lay, Layout)
        d = np.hypot(*(lay.blocks[0, :2] - lay.blocks[1, :2])) / BS
        assert 2.5 <= d <= 4.0
        assert t.contains(lay.blocks, margin=1.2 * BS).all()  # a lane to pass B by the edge
        assert t.contains(lay.blocks).all()
        assert not geometry.overlap(lay.blocks[0], lay.blocks[1], BS)
