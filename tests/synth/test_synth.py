"""The synthetic generator: determinism, the real files' schema, the noise, each action's geometry."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from lfo.capture.ecat import read_session
from lfo.core.actions import ACTIONS, parse_sentence
from lfo.core.angles import wrap_quarter
from lfo.core.constants import BLOCK_SIZE, TABLE_SIDE
from lfo.core.footprints import overlap
from lfo.core.frame_runs import runs_to_mask
from lfo.pipeline.commands import run_command
from lfo.synth.__main__ import main
from lfo.synth.default_data import VERSION, default_dataset
from lfo.synth.kinect import GLYPH_SIDE, MARKERS, KinectCamera, glyph_corners
from lfo.synth.performer import AROUND_MIN_SWEEP_DEG, NEXT_TO_RANGE, perform_session
from lfo.synth.sessions import ACTION_FOLDERS, generate_dataset, simulate_session
from lfo.utils.errors import InputError

B = BLOCK_SIZE


@pytest.fixture(scope="module")
def small_set(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("synth") / "set"
    generate_dataset(out, n_per_action=4, seed=11)
    return out


@pytest.fixture(scope="module")
def sessions() -> dict:
    """One simulated (unwritten) 20-performance session per action."""
    return {a: simulate_session(a, 20, np.random.default_rng([3, i])) for i, a in enumerate(ACTIONS)}


# -- determinism and layout ------------------------------------------------------------------------


def test_deterministic_for_a_seed(tmp_path):
    a = generate_dataset(tmp_path / "a", n_per_action=2, seed=5, actions=("around", "next"))
    b = generate_dataset(tmp_path / "b", n_per_action=2, seed=5, actions=("around", "next"))
    c = generate_dataset(tmp_path / "c", n_per_action=2, seed=6, actions=("around", "next"))
    assert [p.relative_to(tmp_path / "a") for p in a] == [p.relative_to(tmp_path / "b") for p in b]
    for pa, pb, pc in zip(a, b, c):
        assert pa.read_bytes() == pb.read_bytes()
        assert (pa.parent / "truth.json").read_bytes() == (pb.parent / "truth.json").read_bytes()
        assert pa.read_bytes() != pc.read_bytes()


def test_layout_and_sessions_of_twenty(tmp_path, small_set):
    folders = sorted(p.parent.parent.name for p in small_set.glob("*/Session1/files.param"))
    assert folders == sorted(ACTION_FOLDERS.values())
    assert json.loads((small_set / "markers.json").read_text()) == MARKERS
    paths = generate_dataset(tmp_path / "big", n_per_action=23, seed=0, actions=("closer",))
    counts = [len(json.loads((p.parent / "truth.json").read_text())["annotations"]) for p in paths]
    assert [p.parent.name for p in paths] == ["Session1", "Session2"] and counts == [20, 3]


def test_bad_arguments(tmp_path):
    with pytest.raises(InputError, match="mode"):
        generate_dataset(tmp_path, 2, mode="photoreal")
    with pytest.raises(InputError, match="at least one"):
        generate_dataset(tmp_path, 0)
    with pytest.raises(InputError, match="expected one of"):
        generate_dataset(tmp_path, 2, actions=("jump",))


# -- the schema --------------------------------------------------------------------------------------


def _structure(root: ET.Element) -> set[tuple[str, tuple[str, ...]]]:
    """(element path, attribute names) pairs of a files.param (frames and ids ignored)."""
    out = set()

    def walk(el, path):
        p = f"{path}/{el.tag}"
        out.add((p, tuple(sorted(el.attrib))))
        for child in el:
            walk(child, p)

    walk(root, "")
    return out


def test_schema_is_the_real_3d_only_one(small_set):
    path = small_set / "SlideAround" / "Session1" / "files.param"
    raw = path.read_bytes()
    assert raw.startswith(b"\xef\xbb\xbf<?xml version=\"1.0\" encoding=\"utf-8\"?>\n")
    root = ET.fromstring(raw)
    assert root.tag == "session" and root.get("name") == "Session1" and int(root.get("length")) > 0
    objects = root.find("objects")
    assert objects.get("no") == "3" and [o.get("name") for o in objects] == ["Shell", "Stella Artois", "table"]
    protos = {n: [np.array(list(c), int).reshape(5, 5) for c in ids.values()] for n, ids in MARKERS.items()}
    length = int(root.get("length"))
    for obj in objects[:2]:
        assert obj.get("shape") == "Annotator.GlyphBoxObject" and obj.get("generate") == "TRACKED"
        frames = [int(m.get("frame")) for m in obj.iterfind("markers3d/marker")]
        assert frames == sorted(set(frames)) and 0 <= frames[0] and frames[-1] < length
        for face in obj.iterfind("markers3d/marker/face"):
            assert len(face.findtext("bounding").split(",")) == 12
            code = face.findtext("code")
            assert code.endswith(" ") and code.count(" ,") == 24
            bits = np.array(code.replace(" ", "").split(","), int).reshape(5, 5)
            assert any(np.array_equal(np.rot90(p, k), bits) for p in protos[obj.get("name")] for k in range(4))
    table = objects[2]
    assert table.get("shape") == "Annotator.PolygonObject" and table.get("generate") == "MANUAL"
    polys = [np.array(m.text.split(","), float).reshape(-1, 3) for m in table.iterfind("markers3d/marker")]
    assert len(polys) >= 2 and all(p.shape == (4, 3) for p in polys)
    sides = np.linalg.norm(np.roll(polys[0], -1, axis=0) - polys[0], axis=1)
    assert np.allclose(sides, TABLE_SIDE, atol=0.02)  # the full table top, a little annotation noise
    assert not np.allclose(polys[0], polys[1])
    anns = root.findall("annotations/annotation")
    assert len(anns) == 4
    for a in anns:
        assert [c.tag for c in a] == ["duration", "text", "refs", "events", "link"]
        assert parse_sentence(a.findtext("text"), ["Shell", "Stella Artois"])[0] == "around"
        assert int(a.find("duration").get("startFrame")) < int(a.find("duration").get("endFrame"))


@pytest.mark.shared_data
def test_structure_matches_a_real_session(small_set, shared_data):
    real = shared_data / "ecat" / "SlideAround" / "Session1" / "files.param"
    ours = _structure(ET.fromstring((small_set / "SlideAround" / "Session1" / "files.param").read_bytes()))
    theirs = _structure(ET.fromstring(real.read_bytes()))
    assert ours == theirs
    assert json.loads((shared_data / "ecat" / "markers.json").read_text(encoding="utf-8-sig")) == MARKERS


def test_sentences_and_trailing_spaces(sessions):
    texts = [a.text for s in sessions.values() for a in s.annotations]
    assert any(t.endswith(" ") for t in texts) and any(not t.endswith(" ") for t in texts)
    forms = {"closer": " toward ", "away": " away from ", "next_to": " next to ", "past": " past ",
             "around": " around "}
    for action, s in sessions.items():
        for a, p in zip(s.annotations, s.script.performances):
            assert forms[action] in a.text
            assert parse_sentence(a.text, list(s.names)) == (action, p.moving, 1 - p.moving)


# -- the camera ---------------------------------------------------------------------------------------


def test_glyph_geometry_and_camera_pose():
    cam = KinectCamera.random(np.random.default_rng(0))
    assert 1.3 <= np.linalg.norm(cam.position) <= 1.6 and cam.position[1] < 0 < cam.position[2]
    assert np.allclose(cam.rotation.T @ cam.rotation, np.eye(3)) and np.isclose(np.linalg.det(cam.rotation), 1)
    assert cam.to_camera(np.zeros(3))[2] > 1.0  # the table's centre lies ahead, in depth
    poses = np.array([[0.1, 0.05, 0.3], [-0.2, 0.1, -1.0]])
    for face in ("top", "+x", "+y"):
        c, n = glyph_corners(poses, face)
        assert np.allclose(np.linalg.norm(np.roll(c, -1, axis=1) - c, axis=2), GLYPH_SIDE)
        winding = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 1])
        assert np.allclose(winding / np.linalg.norm(winding, axis=1, keepdims=True), n)
        centre = c.mean(1) - n * B / 2
        assert np.allclose(centre[:, :2], poses[:, :2]) and np.allclose(centre[:, 2], B / 2)
    assert np.allclose(cam.to_table(cam.to_camera(c)), c)


def test_noise_kinds(sessions):
    s = sessions["around"]
    obs = s.observations
    truth_cam, noisy = np.concatenate([o.truth for o in obs]), np.concatenate([o.corners for o in obs])
    flick = np.concatenate([o.flicker for o in obs])
    finite = np.isfinite(noisy).all(axis=(1, 2))
    assert (~finite).sum() > 0  # corners without depth
    assert flick.sum() > 0  # single-frame flicker ...
    err = np.abs(noisy[..., 2] - truth_cam[..., 2]).max(1)
    assert np.all(err[flick & finite] > 0.04) and np.median(err[~flick & finite]) < 0.005  # ... far off; the rest mm
    ok = finite & ~flick
    dz = (noisy[ok][..., 2] - truth_cam[ok][..., 2]).ravel()
    z = truth_cam[ok][..., 2].ravel()
    near, far = dz[z < np.percentile(z, 25)], dz[z > np.percentile(z, 75)]
    assert 0.0008 < near.std() < far.std() < 0.006  # depth noise of a few mm, growing with depth
    assert np.allclose(noisy[ok][..., 2] * 1000, np.round(noisy[ok][..., 2] * 1000))  # millimetre depth
    for o, seen in zip(obs, s.seen()):
        assert 0 < (~seen).sum() < 0.5 * s.length  # blocks go unseen for some frames
        for g in set(o.glyphs):  # faces drop in and out: many separate runs of detections
            frames = o.frames[np.array(o.glyphs) == g]
            assert (np.diff(frames) > 1).sum() >= 5
    codes = {tuple(c) for o in obs for c in o.codes}
    assert len(codes) > 6  # codes as read come rotated: more variants than the 6 glyphs


def test_fast_writer_writes_what_elementtree_writes(sessions):
    from dataclasses import replace

    from lfo.synth.ecat_writer import AnnotationRecord, SessionRecord, session_text, session_tree

    s = sessions["past"]
    rec = s.record()
    rec.blocks[0] = replace(rec.blocks[0], name='Sh"ell & <co>\t')
    rec.annotations = [AnnotationRecord("a1", 3, 9, 'Slide <Sh"ell> & co past Stella Artois ')] + rec.annotations
    empty = SessionRecord("S", 5, [replace(b, frames=b.frames[:0], corners=b.corners[:0], codes=b.codes[:0])
                                   for b in rec.blocks], [], [])
    for r in (rec, empty):
        for token in ("-inf", "-∞"):
            assert session_text(r, token) == ET.tostring(session_tree(r, token), encoding="unicode")


def test_writer_round_trips_through_the_reader(small_set):
    session = read_session(small_set / "SlideNext" / "Session1")
    truth = json.loads((small_set / "SlideNext" / "Session1" / "truth.json").read_text())
    rot, pos = np.array(truth["camera"]["rotation"]), np.array(truth["camera"]["position"])
    poses = np.array(truth["poses"])
    assert list(session.blocks) == truth["names"] and len(session.annotations) == len(truth["annotations"])
    assert [(a.start, a.end, a.text) for a in session.annotations] == [
        (a["start"], a["end"], a["sentence"]) for a in truth["annotations"]]
    for i, track in enumerate(session.blocks.values()):
        c = track.corners @ rot.T + pos  # camera -> table with the true camera pose
        n = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 1])
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        centre = c.mean(1)[:, :2] - n[:, :2] * B / 2
        err = np.hypot(*(centre - poses[track.frames, i, :2]).T)
        assert np.median(err) < 0.005  # faces are where the truth says the block is


# -- the performer -------------------------------------------------------------------------------------


def _bearing_sweep(rel: np.ndarray) -> float:
    ang = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    return float(np.degrees(ang[-1] - ang[0]))


@pytest.mark.parametrize("action", ACTIONS)
def test_action_geometry(action, sessions):
    s = sessions[action]
    poses, lifted = s.script.poses, s.script.lifted
    free = ~lifted.any(1)
    assert not overlap(poses[free, 0], poses[free, 1], B, tol=-0.002).any()  # cubes never interpenetrate
    assert np.abs(poses[..., :2]).max() < TABLE_SIDE / 2 - B / 2  # and stay on the table
    perfs = s.script.performances
    assert {p.moving for p in perfs} == {0, 1}
    sweeps = []
    for p in perfs:
        m, st = p.moving, 1 - p.moving
        seg = poses[p.onset: p.release_end + 1]
        assert np.ptp(seg[:, st], axis=0).max() == 0  # the static block stays put
        assert np.ptp(poses[p.start - 15: p.onset], axis=0).max() < 1e-3  # both at rest before the span
        assert np.ptp(poses[p.release_end: p.end + 16], axis=0).max() < 1e-3  # ... and after
        rel = seg[:, m, :2] - seg[0, st, :2]
        d = np.hypot(*rel.T) / B
        v = np.hypot(*np.diff(seg[:, m, :2], axis=0).T) * 30
        assert v.max() < 1.4 and v[0] < 0.15  # a hand's speed, starting from rest
        assert v[: p.stop - p.onset].std() / v[: p.stop - p.onset].mean() > 0.25  # uneven speed
        wobble = seg[p.stop - p.onset:, m] - seg[-1, m]
        assert 0 < np.abs(wobble[:, :2]).max() < 0.01  # a small release jitter, then rest
        if action == "closer":
            assert d[-1] <= 0.7 * d[0] and d[-1] < d[0] - 1
        elif action == "away":
            assert d[-1] >= d[0] + 1.5
        elif action == "next_to":
            assert NEXT_TO_RANGE[0] <= d[-1] <= NEXT_TO_RANGE[1] and d[0] > 2.5
            assert abs(math.degrees(wrap_quarter(seg[-1, m, 2] - seg[-1, st, 2]))) < 10  # squared up
        elif action == "past":
            u = -rel[0] / np.linalg.norm(rel[0])  # from the mover's start towards the static block
            along = rel @ u
            assert along[0] < -2 * B and along[-1] > 1.2 * B  # ends beyond it ...
            assert d.min() > 1.2  # ... having gone alongside, not through
            beside = rel[np.argmin(np.abs(along))]
            assert abs(u[0] * beside[1] - u[1] * beside[0]) > 1.2 * B  # passing at the side
        elif action == "around":
            sweep = _bearing_sweep(rel)
            assert abs(sweep) >= max(300.0, AROUND_MIN_SWEEP_DEG) and d.min() > 1.45
            assert (sweep < 0) == p.clockwise
            sweeps.append(sweep)
        assert p.start <= p.onset + 5 and p.end >= p.release_end - 5
    if action == "around":
        assert min(sweeps) < 0 < max(sweeps)  # clockwise and counter-clockwise


def test_around_starts_as_far_out_as_people_did():
    """People started "around" 1.4-3.3 block sizes off the other cube, and the agents' layouts
    start 2.5-4 apart; performances that all began within 2.6 left the learned model blind there."""
    starts = []
    for seed in range(3):
        s = perform_session("around", 20, np.random.default_rng(seed))
        for p in s.performances:
            rel = s.poses[p.onset, p.moving, :2] - s.poses[p.onset, 1 - p.moving, :2]
            starts.append(np.hypot(*rel) / B)
    assert min(starts) > 1.45 and max(starts) > 2.8
    assert sum(d > 2.6 for d in starts) >= 3


def test_yaw_drifts_while_sliding():
    s = perform_session("past", 20, np.random.default_rng(4))
    turns = [abs(s.poses[p.release_end, p.moving, 2] - s.poses[p.onset, p.moving, 2]) for p in s.performances]
    assert np.median(np.degrees(turns)) > 1.0


# -- default data and the command -------------------------------------------------------------------------


def test_default_dataset_is_generated_once(tmp_path, monkeypatch):
    monkeypatch.setenv("LFO_CACHE", str(tmp_path))
    first = default_dataset(seed=2)
    assert first == tmp_path / f"synthetic-v{VERSION}-s2"
    params = sorted(first.glob("*/Session1/files.param"))
    assert len(params) == 5
    stamp = [(p.stat().st_mtime_ns, p.stat().st_size) for p in params]
    assert default_dataset(seed=2) == first
    assert [(p.stat().st_mtime_ns, p.stat().st_size) for p in params] == stamp  # reused, not rewritten
    assert [p.name for p in tmp_path.iterdir()] == [f"synthetic-v{VERSION}-s2"]  # no temporary folders left
    n = sum(len(json.loads((p.parent / "truth.json").read_text())["annotations"]) for p in params)
    assert n == 100


def test_default_dataset_modes_have_their_own_folders(tmp_path, monkeypatch):
    monkeypatch.setenv("LFO_CACHE", str(tmp_path))
    with pytest.raises(InputError, match="mode"):
        default_dataset(seed=2, mode="painted")
    assert list(tmp_path.iterdir()) == []  # nothing half-made left behind
    assert default_dataset(seed=3, mode="geometric") == tmp_path / f"synthetic-v{VERSION}-s3"


def test_command(tmp_path, capsys):
    out = tmp_path / "cli"
    assert run_command("synth", main, [f"out={out}", "n=2", "seed=1"]) == 0
    assert len(list(out.glob("*/Session1/files.param"))) == 5 and "wrote 5 sessions" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exc:
        run_command("synth", main, [f"out={out}", "n=2"])
    assert exc.value.code == 2 and "not an empty folder" in capsys.readouterr().err
    assert run_command("synth", main, [f"out={out}", "n=1", "overwrite=true"]) == 0
    assert len(json.loads((out / "SlideAway" / "Session1" / "truth.json").read_text())["annotations"]) == 1
    with pytest.raises(SystemExit):
        run_command("synth", main, ["n=2"])
    assert "out=DIR is required" in capsys.readouterr().err


def test_seen_frames_read_back_from_a_file(tmp_path, sessions):
    from lfo.synth.sessions import _seen_in_file, write_synthetic_session

    s = sessions["closer"]
    path = write_synthetic_session(tmp_path / "s", s)
    in_file = _seen_in_file(path, s)  # what mode=rendered records as "seen"
    for o, geometric, read in zip(s.observations, s.seen(), in_file):
        assert np.all(read[geometric])  # every frame with a usable face has a finite face in the file
        extra = np.flatnonzero(read & ~geometric)
        assert set(extra) <= set(o.frames[o.flicker])  # the others hold only flicker faces


def test_truth_masks_match_observations(sessions):
    s = sessions["past"]
    truth = s.truth()
    for i, name in enumerate(s.names):
        mask = runs_to_mask(truth["seen"][name], truth["length"])
        assert np.array_equal(mask, s.seen()[i])
        assert not mask[s.script.lifted[:, i]].any()  # a lifted block is never seen
