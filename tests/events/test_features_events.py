"""Support plane, face repair and hand/block relations of the event features."""

from __future__ import annotations

import numpy as np
import pytest

from lfo.capture.ecat_learning import LearningSession
from lfo.capture.event_scene import (
    COLOUR_CAMERA,
    clean_faces,
    colour_camera_centre,
    estimate_plane,
    scene_tracks,
    usable_faces,
)
from lfo.features.events import EVENT_FEATURE_SETS as FEATURE_SETS
from lfo.features.events import feature_names, session_features
from tests.helpers.events_synth import BLOCK, UP, face_corners, session_frames


def _session(prep="To", seed=0, noise=0.0):
    rigs, glyphs = session_frames(prep, np.random.default_rng(seed), noise=noise)
    return LearningSession(file=__import__("pathlib").Path("syn.xml"), name="s", rig=rigs, glyphs=glyphs)


def test_plane_normal_and_height_recovered():
    s = _session(noise=0.002)
    plane = estimate_plane(usable_faces(s.glyphs), s.rig)
    assert np.degrees(np.arccos(abs(plane.ez @ UP))) < 2.0
    assert plane.ez @ UP > 0  # up, against gravity
    heights = plane.project(s.glyphs.mean(axis=-2))[..., 2]
    assert np.median(heights) == pytest.approx(BLOCK / 2, abs=0.01)  # glyph centres at mid-height


def test_plane_orientation_flips_to_up_with_rig_side():
    s = _session()
    plane = estimate_plane(usable_faces(s.glyphs), s.rig)
    shoulders = s.rig[:, 1] - plane.origin
    assert (shoulders @ plane.ez > 0).all()


def _background(corner: np.ndarray, depth: float) -> np.ndarray:
    """What the Kinect reports for a glyph corner whose depth pixel sees ``depth``: the same colour-camera ray."""
    return COLOUR_CAMERA + (corner - COLOUR_CAMERA) * (depth / corner[..., 2:])


def test_bad_depth_corners_repaired():
    truth = np.stack([[face_corners(0.1 * i, 0.0), face_corners(0.4, 0.3)] for i in range(6)])
    g = truth.copy()
    g[1, 0, 2] = _background(g[1, 0, 2], 3.0)  # one corner sees the background
    g[2, 0, 2] = _background(g[2, 0, 2], 3.0)  # two adjacent corners do
    g[2, 0, 3] = _background(g[2, 0, 3], 2.6)
    g[3, 1, :, :] = np.nan  # unusable face
    faces, edge_only = clean_faces(g)
    np.testing.assert_allclose(faces[1, 0], truth[1, 0], atol=1e-9)  # parallelogram completion
    assert edge_only[2, 0] and not edge_only[1, 0]
    fixed = usable_faces(g)
    np.testing.assert_allclose(fixed[2, 0], truth[2, 0], atol=1e-6)  # completed with the neighbours' normal
    assert np.isnan(fixed[3, 1]).all()


def test_a_block_whose_face_is_never_whole_is_completed_along_the_rays():
    """A static block with the same two background corners in every frame has no whole face to borrow from."""
    truth = np.stack([[face_corners(0.1 * i, 0.0), face_corners(0.4, 0.3)] for i in range(6)])
    g = truth.copy()
    g[:, 1, 2] = _background(g[0, 1, 2], 3.4)
    g[:, 1, 3] = _background(g[0, 1, 3], 1.9)
    assert clean_faces(g)[1][:, 1].all()  # edge-only in every frame
    np.testing.assert_allclose(usable_faces(g)[:, 1], truth[:, 1], atol=1e-6)
    g[:, 1, 2, 2] += 2.0  # off its ray (not what the sensor does): no square fits, the face stays unusable
    assert not np.isfinite(usable_faces(g)[:, 1]).all(axis=(-1, -2)).any()


def test_real_bad_corners_lie_on_colour_camera_rays(real_learning):
    """The colour camera's centre is what the recordings show, and completing along the rays finds the block.

    For real faces with three good corners the fourth is known exactly (parallelogram); moving one
    more good corner to the background along its ray and completing the face from the rays must
    put the block's centre near the exact one.
    """
    from lfo.capture.ecat_learning import read_sessions
    from lfo.capture.event_scene import _corner_fits, _glyph_side, face_frames, square_from_rays

    sessions = read_sessions(real_learning)
    centre = colour_camera_centre(np.concatenate([s.glyphs for s in sessions]))
    assert np.linalg.norm(centre - COLOUR_CAMERA) < 0.005
    errors = []
    for s in sessions:
        g = s.glyphs
        side = _glyph_side(g)
        ok = _corner_fits(g, side, 0.25)
        for t, b in zip(*np.nonzero(ok[..., 0, 1] & ok[..., 1, 2] & ok[..., 0, 2] & ~ok[..., 3, 0])):
            exact = g[t, b].copy()
            exact[3] = g[t, b, 0] + g[t, b, 2] - g[t, b, 1]
            probe = g[t, b].copy()
            probe[2] = _background(probe[2], probe[2, 2] + 2.0)  # corner 2 now sees the background too
            c, n, _, _ = face_frames(np.stack([exact, square_from_rays(probe, 0, side)]))
            centres = c - n * BLOCK / 2
            errors.append(np.linalg.norm(centres[1] - centres[0]))
    assert len(errors) > 100
    assert np.median(errors) < 0.05  # metres; a lost block is filled in at the plane's origin, ~0.3 m off


def test_real_sessions_lose_almost_no_block(real_learning):
    from lfo.capture.ecat_learning import read_sessions

    lost = [s.key for s in read_sessions(real_learning) if s.events and (scene_tracks(s)[0].seen.mean(0) < 0.3).any()]
    assert len(lost) <= 3, lost  # 31 sessions lost a block before faces were completed along the rays


def test_tracks_follow_the_push():
    s = _session("To", seed=3, noise=0.001)
    tr, _ = scene_tracks(s)
    d = np.linalg.norm(tr.blocks[:, 0, :2] - tr.blocks[:, 1, :2], axis=1)
    assert d[0] == pytest.approx(4.5 * BLOCK, abs=0.02) and d[-1] == pytest.approx(1.6 * BLOCK, abs=0.02)
    assert tr.hand_index == 4  # the left hand is the active one
    speed1 = np.linalg.norm(np.diff(tr.blocks[:, 1, :2], axis=0), axis=1)
    assert speed1.max() < 0.003  # the static block stays put


def test_qualitative_relations_of_a_push_towards():
    s = _session("To", seed=5)
    names = feature_names("qual")
    f = session_features(s, "qual")
    mid = slice(20, 40)
    q1 = f[mid, names.index("b0-b1.qtc1")]
    assert (q1 == -1).mean() > 0.8  # block 0 moves towards block 1
    assert f[mid, names.index("b0.mos")].mean() > 0.8 and f[mid, names.index("b1.mos")].mean() < 0.2
    assert (f[mid, names.index("hand.ahead_of_b0")] == -1).mean() > 0.8  # hand behind: a push
    away = session_features(_session("From", seed=5), "qual")
    assert (away[mid, names.index("b0-b1.qtc1")] == 1).mean() > 0.8


@pytest.mark.parametrize("fs", FEATURE_SETS)
def test_feature_names_match_columns(fs):
    f = session_features(_session(), fs)
    assert f.shape[1] == len(feature_names(fs)) and f.dtype == np.float32 and np.isfinite(f).all()


def test_unknown_feature_set():
    with pytest.raises(ValueError, match="qual, quant, both"):
        feature_names("fancy")


def test_real_sessions_blocks_rest_on_the_estimated_plane(real_learning):
    """Not true by construction: a wrong normal would make moving blocks rise and sink, and hands dip."""
    from lfo.capture.ecat_learning import HAND_JOINTS, read_sessions
    from lfo.capture.event_scene import face_frames

    spread, hands_above, tilts = [], [], []
    for s in read_sessions(real_learning):
        g = usable_faces(s.glyphs)
        plane = estimate_plane(g, s.rig)
        c, n, _, _ = face_frames(g)
        h = plane.project(c - n * BLOCK / 2)[..., 2]  # (T, 2) centre heights
        h = h[:, np.isfinite(h).any(0)]
        q = np.nanpercentile(h, [25, 75], axis=0)
        spread.append(np.max(q[1] - q[0]))
        hand = plane.project(s.rig[:, list(HAND_JOINTS)])[..., 2]
        hands_above.append(np.nanmean(hand > 0))
        tilts.append(np.degrees(np.arccos(plane.ez[1])))  # angle from the camera's +y (up)
    # centres keep their height (to a third of a block; rolling cubes rise a little) while blocks travel
    # ~0.5 m: a normal 20 degrees off would make that 0.17 m
    assert np.median(spread) < 0.05
    assert np.nanmedian(hands_above) > 0.99
    assert max(tilts) < 45
