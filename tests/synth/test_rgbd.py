"""Rendered RGB-D captures: markers detected with cv2.aruco, lifted with depth, read back by lfo.capture."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lfo.core.constants import BLOCK_SIZE
from lfo.sim3d.scene import CameraPose, Scene
from lfo.synth.rgbd import MarkerCamera, glyph_codes, marker_faces, pose_scene


def test_one_frame_lifts_faces_onto_the_cubes():
    camera = CameraPose.look_at((0.1, -1.3, 0.8), (0.0, 0.0, 0.0))
    scene = Scene.build(camera=camera)
    poses = np.array([[0.2, 0.1, 0.3], [-0.25, -0.1, -0.4]])
    pose_scene(scene, poses)
    cam = MarkerCamera(scene, noise=None)
    try:
        rgb, depth = cam.frame()
        dets = cam.detect(rgb, depth)
    finally:
        cam.close()
    faces = marker_faces()
    seen = {faces[d.marker][0] for d in dets}
    assert seen == {0, 1}, f"both cubes' markers should be found, got ids {[d.marker for d in dets]}"
    rot_kinect = camera.rotation() @ np.diag([-1.0, 1.0, -1.0])  # Kinect camera -> table
    for det in dets:
        c = det.corners @ rot_kinect.T + np.asarray(camera.pos)  # into the table frame
        side = np.linalg.norm(np.diff(np.vstack([c, c[:1]]), axis=0), axis=1)
        # About 1 px of corner error at 640 x 480 and 1.4 m is 3 mm; oblique faces get more.
        assert side == pytest.approx([0.0874] * 4, abs=0.01), "lifted glyph is not the printed size"
        normal = np.cross(c[1] - c[0], c[2] - c[1])
        normal /= np.linalg.norm(normal)
        centre = c.mean(axis=0) - normal * BLOCK_SIZE / 2  # outward normal: the block centre is behind
        b = faces[det.marker][0]
        truth = np.array([*poses[b, :2], BLOCK_SIZE / 2])
        assert np.linalg.norm(centre - truth) < 0.006, f"marker {det.marker}: centre {centre} vs {truth}"


def test_glyph_codes_cover_every_face():
    codes = glyph_codes(("Shell", "Stella Artois"))
    assert all(len(c) == 6 and all(v.shape == (25,) for v in c.values()) for c in codes)
    assert not np.array_equal(codes[0]["front"], codes[1]["front"])


@pytest.mark.slow
def test_rendered_session_round_trip(tmp_path):
    from lfo.capture.demos import load_captures
    from lfo.capture.ecat import read_session
    from lfo.synth.sessions import compare_to_truth, generate_dataset

    [path] = generate_dataset(tmp_path, n_per_action=1, seed=4, mode="rendered", actions=["past"])
    truth = json.loads((path.parent / "truth.json").read_text())
    session = read_session(path)
    assert [(a.id, a.start, a.end, a.text.strip()) for a in session.annotations] == \
        [(a["id"], a["start"], a["end"], a["text"].strip()) for a in truth["annotations"]], "annotations must be preserved"
    result = load_captures(path)
    report = result.reports[0]
    assert report.faces_rejected == 0 and "codes not checked" not in " ".join(report.notes)
    rt = compare_to_truth(result.demos, tmp_path)  # the frames in which each block was detected
    ok = (rt.position < 0.01) & (np.degrees(rt.yaw) < 3)
    good, total = int(ok.sum()), len(ok)
    assert total > 100
    assert good / total >= 0.95, f"only {good / total:.1%} of visible frames within 1 cm / 3 deg"
