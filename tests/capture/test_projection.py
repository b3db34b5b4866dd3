"""Projection of glyph faces to table poses, glyph-code matching, and cleaning."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.capture.cleaning import CleaningParams, clean_poses, fill_gaps, reject_flicker, smooth_poses
from lfo.capture.ecat import read_session
from lfo.capture.projection import code_distance, load_markers, project_block, symmetries
from lfo.capture.table_frame import fit_table_frame
from lfo.core.angles import wrap_quarter
from tests.helpers.ecat_fixture import NAMES, default_poses, glyph_codes, write_markers, write_session


def _project(tmp_path, **kw):
    path = write_session(tmp_path / "S", **kw)
    protos = load_markers(write_markers(tmp_path / "markers.json"))
    s = read_session(path)
    frame = fit_table_frame([t for _, t in s.table])
    out = []
    for name in NAMES:
        other = [c for n, v in protos.items() if n != name for c in v]
        out.append(project_block(s.blocks[name], frame, s.length, protos[name], other))
    return s, out


def _yaw_err(a, b):
    return np.abs(wrap_quarter(np.asarray(a) - np.asarray(b)))


def test_symmetries_and_code_distance():
    code = np.array(list(glyph_codes()["Shell"][0]), dtype=np.int8)
    sym = symmetries(code)
    assert sym.shape == (8, 25) and len({tuple(r) for r in sym}) == 8  # an asymmetric code
    reads = np.stack([sym[3], sym[6], 1 - code])  # rotated, transposed+rotated, inverted
    d = code_distance(reads, [code])
    assert d[0] == 0 and d[1] == 0 and d[2] > 2
    assert code_distance(np.full((1, 25), -1, np.int8), [code])[0] == 0  # unknown code: nothing to contradict


@pytest.mark.parametrize("native", [False, True])
def test_exact_faces_give_exact_poses(tmp_path, native):
    _, (a, b) = _project(tmp_path, native=native)
    truth = default_poses()
    for i, bp in enumerate((a, b)):
        np.testing.assert_allclose(bp.poses[:, :2], truth[:, i, :2], atol=1e-4)
        assert _yaw_err(bp.poses[:, 2], truth[:, i, 2]).max() < math.radians(0.05)
        assert bp.faces_rejected == 0 and (bp.faces_used == 2).all()


def test_side_faces_alone_build_the_footprint(tmp_path):
    _, (a, b) = _project(tmp_path, side_only=True)
    truth = default_poses()
    np.testing.assert_allclose(a.poses[:, :2], truth[:, 0, :2], atol=1e-4)
    assert _yaw_err(b.poses[:, 2], truth[:, 1, 2]).max() < math.radians(0.05)


def test_wrong_codes_are_rejected(tmp_path):
    path = write_session(tmp_path / "S")
    s = read_session(path)
    frame = fit_table_frame([t for _, t in s.table])
    protos = load_markers(write_markers(tmp_path / "markers.json"))
    # Attribute Shell's faces to Stella Artois: every face's code belongs to the other block.
    bp = project_block(s.blocks["Shell"], frame, s.length, protos["Stella Artois"], protos["Shell"])
    assert bp.code_rejected == len(s.blocks["Shell"].frames) and np.isnan(bp.poses).all()


def test_an_outlier_face_is_outvoted(tmp_path):
    path = write_session(tmp_path / "S")
    s = read_session(path)
    track = s.blocks["Shell"]
    frame = fit_table_frame([t for _, t in s.table])
    rows = np.flatnonzero(track.frames == 10)
    track.corners[rows[1]] += frame.rotation[0] * 0.10  # one face misplaced by 10 cm in frame 10
    bp = project_block(track, frame, s.length)
    np.testing.assert_allclose(bp.poses[10, :2], default_poses()[10, 0, :2], atol=1e-4)
    assert bp.faces_rejected == 1


def test_fill_gaps_interpolates_yaw_on_the_quarter_circle():
    poses = np.full((11, 3), np.nan)
    poses[0] = [0, 0, math.radians(40)]
    poses[10] = [1, 2, math.radians(-40)]  # = +50 deg mod 90: the short way is +10 deg
    filled, n = fill_gaps(poses)
    assert n == 9
    np.testing.assert_allclose(filled[5, :2], [0.5, 1.0])
    assert abs(math.degrees(wrap_quarter(filled[5, 2])) - 45) < 1e-6 or abs(math.degrees(filled[5, 2]) + 45) < 1e-6
    assert np.isfinite(filled).all()


def test_flicker_is_rejected_and_motion_is_kept():
    t = np.arange(60)
    poses = np.column_stack([0.01 * t, np.zeros(60), np.zeros(60)])  # 0.3 m/s: a real slide
    poses[30, 1] = 0.2  # one frame 20 cm off: no hand does that in 1/30 s
    poses[40, 2] = math.radians(35)  # a one-frame yaw misread
    out, n = reject_flicker(poses, CleaningParams())
    assert n == 2 and np.isnan(out[30]).all() and np.isnan(out[40]).all()
    res = clean_poses(poses, CleaningParams(smooth=0))
    np.testing.assert_allclose(res.poses[:, 0], 0.01 * t, atol=1e-9)
    assert res.flicker == 2 and res.filled == 2


def test_smoothing_is_light_and_keeps_a_still_block_still():
    rng = np.random.default_rng(1)
    poses = np.column_stack([rng.normal(0, 0.003, 200), rng.normal(0, 0.003, 200), wrap_quarter(math.radians(44) + rng.normal(0, 0.02, 200))])
    sm = smooth_poses(poses, 3)
    assert sm[:, :2].std() < poses[:, :2].std()
    assert np.abs(wrap_quarter(sm[:, 2] - math.radians(44))).max() < 0.05  # averaged across the +-45 deg wrap


def test_a_long_gap_is_rest_then_slide_not_a_drag_across_the_table():
    poses = np.full((200, 3), np.nan)
    poses[:20] = [0.0, 0.0, 0.1]
    poses[180:] = [0.5, 0.0, 0.1]  # reappears 0.5 m away after 160 unseen frames
    filled, n = fill_gaps(poses, max_gap=30, speed=0.5)
    assert n == 160
    np.testing.assert_allclose(filled[:151, 0], 0.0)  # rests where it was last seen ...
    assert filled[151:180, 0].min() > 0.0 and np.allclose(np.diff(filled[150:181, 0]), 0.5 / 30)  # ... then slides at 0.5 m/s
    short = np.full((40, 3), np.nan)
    short[0], short[20] = [0, 0, 0], [0.2, 0, 0]
    np.testing.assert_allclose(fill_gaps(short, max_gap=30)[0][10, 0], 0.1)  # a short gap is a straight ramp
