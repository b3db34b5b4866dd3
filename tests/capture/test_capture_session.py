"""One synthetic session through the capture path, every field of every demonstration checked against
what the session was made of (its script, annotations and the cut's arithmetic), plus the skipped ones."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.capture.demos import load_captures, process_session
from lfo.core.actions import sentence_for
from lfo.core.constants import BLOCK_SIZE, FPS
from lfo.synth.ecat_writer import AnnotationRecord
from lfo.synth.sessions import simulate_session, write_synthetic_session
from lfo.utils.errors import InputError

MARGIN = 15


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    sim = simulate_session("closer", 3, np.random.default_rng(11))
    good = list(sim.annotations)
    sim.annotations.append(AnnotationRecord("bad-verb", good[0].start, good[0].end, "Slide Shell sideways of Stella Artois"))
    sim.annotations.append(AnnotationRecord("empty", good[1].start, good[1].start, good[1].text))
    sim.annotations.append(AnnotationRecord("off-end", sim.length - 40, sim.length + 500, good[2].text))
    path = write_synthetic_session(tmp_path_factory.mktemp("capture") / "SlideCloser" / "Session1", sim)
    return sim, good, path


@pytest.fixture()
def session(written):
    """Read afresh for every test (a module-scoped result would credit one test alone with every
    function the reading runs, and mutation testing would then run only that one)."""
    sim, good, path = written
    demos, report, capture = process_session(path, margin=MARGIN)
    return sim, good, demos, report, capture, path


def test_every_good_annotation_becomes_one_demonstration_in_order(session):
    sim, good, demos, report, capture, _ = session
    assert [d.source["annotation"] for d in demos] == [a.id for a in good] + ["off-end"]
    assert report.demonstrations == len(demos) == 4
    assert report.frames == sum(len(d.frames) for d in demos)
    assert report.skipped == 2 and report.session == "SlideCloser/Session1"
    assert any(n.startswith("annotation bad-verb ('Slide Shell sideways of Stella Artois') skipped: ") for n in report.notes)
    start = good[1].start
    assert f"annotation empty ({good[1].text!r}) skipped: empty span [{start}, {start}]" in report.notes
    assert capture.names == list(sim.names) and capture.poses.shape == (sim.length, 2, 3)


def test_the_cut_spans_the_annotation_and_its_margins(session):
    sim, good, demos, _, _, _ = session
    for demo, ann in zip(demos, good + [None]):
        if ann is None:  # the span runs off the session's end: cut at its last frame
            assert demo.source["span"] == [sim.length - 40, sim.length + 500]
            assert demo.source["frame0"] == sim.length - 40 - MARGIN and len(demo.frames) == 40 + MARGIN
            continue
        a, b = max(0, ann.start - MARGIN), min(sim.length - 1, ann.end + MARGIN)
        assert demo.source["span"] == [ann.start, ann.end] and demo.source["frame0"] == a
        assert len(demo.frames) == b - a + 1
        assert demo.source["text"] == " ".join(ann.text.split())  # the reader normalises the spaces
        assert demo.source["session"] == "SlideCloser/Session1"


def test_each_demonstration_names_its_mover_and_keeps_the_capture_constants(session):
    sim, good, demos, _, capture, _ = session
    for demo, perf in zip(demos, sim.script.performances):
        mover = sim.names[perf.moving]
        other = sim.names[1 - perf.moving]
        assert demo.moving == perf.moving and demo.names == list(sim.names)
        assert demo.sentence == sentence_for("closer", mover, other) and demo.action == "closer"
        assert demo.block_size == BLOCK_SIZE and demo.fps == FPS
        assert demo.table == capture.frame.extent and all(type(v) is float for v in demo.table)
        assert np.array_equal(demo.start, demo.frames[0]) and demo.start is not demo.frames[0]
        assert demo.frames.shape[1:] == (2, 3)
        assert np.all((demo.frames[:, :, 2] >= -math.pi / 4) & (demo.frames[:, :, 2] < math.pi / 4))


def test_filled_runs_are_the_unseen_frames_of_each_block(session):
    sim, good, demos, _, _, _ = session
    seen = sim.seen()
    for demo in demos:
        assert set(demo.source["filled"]) == set(sim.names)
        a = demo.source["frame0"]
        for i, name in enumerate(sim.names):
            mask = np.zeros(len(demo.frames), bool)
            for s, e in demo.source["filled"][name]:
                mask[s:e] = True
            unseen = ~seen[i][a:a + len(demo.frames)]
            # a frame the cleaner filled was not seen; most unseen frames are filled
            assert not np.any(mask & ~unseen)
            assert mask.sum() >= 0.5 * unseen.sum()


def test_load_captures_reads_the_folder_with_the_same_result(session):
    sim, good, demos, report, _, _ = session
    result = load_captures(session_root(session))
    assert [d.source["annotation"] for d in result.demos] == [d.source["annotation"] for d in demos]
    assert [r.skipped for r in result.reports] == [2]
    assert any("no markers.json found" in n for n in result.reports[0].notes)
    assert all(np.array_equal(x.frames, y.frames) for x, y in zip(result.demos, demos))


def session_root(session):
    return session[5].parents[2]


def _with_markers(written, tmp_path, markers: dict):
    import shutil

    from lfo.utils import atomic

    sim, good, path = written
    folder = tmp_path / "SlideCloser" / "Session1"
    shutil.copytree(path.parent, folder)
    atomic.write_json(tmp_path / "markers.json", markers)
    return load_captures(tmp_path)


def test_the_glyph_prototypes_beside_the_sessions_are_checked(written, tmp_path):
    from lfo.synth.kinect import load_markers

    markers = load_markers()
    plain = load_captures(written[2])
    checked = _with_markers(written, tmp_path, markers)
    assert not any("markers.json" in n or "glyph" in n for n in checked.reports[0].notes)
    assert len(checked.demos) == len(plain.demos) == 4
    assert checked.reports[0].faces_rejected >= plain.reports[0].faces_rejected


def test_swapped_glyph_prototypes_reject_the_blocks(written, tmp_path):
    from lfo.synth.kinect import load_markers

    markers = load_markers()
    a, b = list(markers)
    result = _with_markers(written, tmp_path, {a: markers[b], b: markers[a]})
    report = result.reports[0]
    assert result.demos == [] and report.skipped == 6  # every annotation, the good and the bad ones
    assert any(n.startswith("block(s) ") and "never seen: 6 annotation(s) skipped" in n for n in report.notes)
    assert report.faces_rejected > 0


def test_a_block_without_prototypes_is_read_unchecked_with_a_note(written, tmp_path):
    from lfo.synth.kinect import load_markers

    markers = load_markers()
    a, b = list(markers)
    report = _with_markers(written, tmp_path, {a: markers[a]}).reports[0]
    assert f"block {b!r} has no glyph prototypes: codes not checked" in report.notes
    assert report.demonstrations == 4


def test_the_default_margin_is_15_frames_each_side(written):
    sim, good, path = written
    demos, _, _ = process_session(path)
    ann = good[1]
    assert demos[1].source["frame0"] == ann.start - 15
    assert len(demos[1].frames) == min(sim.length - 1, ann.end + 15) - (ann.start - 15) + 1


@pytest.fixture(scope="module")
def two_sessions(tmp_path_factory):
    root = tmp_path_factory.mktemp("two")
    for k, seed in ((1, 21), (2, 22)):
        write_synthetic_session(root / "SlideCloser" / f"Session{k}", simulate_session("closer", 2, np.random.default_rng(seed)))
    return root


def test_every_session_under_the_folder_is_read_in_order(two_sessions):
    seen = []

    def progress(items):
        seen.append(list(items))
        return seen[-1]

    result = load_captures(two_sessions, progress=progress)
    assert [r.session for r in result.reports] == ["SlideCloser/Session1", "SlideCloser/Session2"]
    assert [s.session for s in result.sessions] == ["SlideCloser/Session1", "SlideCloser/Session2"]
    assert [d.source["session"] for d in result.demos] == ["SlideCloser/Session1"] * 2 + ["SlideCloser/Session2"] * 2
    assert len(seen) == 1 and [p.parent.name for p in seen[0]] == ["Session1", "Session2"]


def test_margin_zero_cuts_the_span_alone_and_a_negative_one_is_refused(written):
    sim, good, path = written
    demos = load_captures(path, margin=0).demos
    assert [(d.source["frame0"], len(d.frames)) for d in demos[:3]] == [(a.start, a.end - a.start + 1) for a in good]
    with pytest.raises(InputError) as err:
        load_captures(path, margin=-1)
    assert err.value.message == "margin=-1: expected frames >= 0"


def test_an_explicit_markers_file_is_used(written, tmp_path):
    from lfo.synth.kinect import load_markers
    from lfo.utils import atomic

    markers = load_markers()
    a, b = list(markers)
    elsewhere = tmp_path / "elsewhere" / "glyphs.json"
    atomic.write_json(elsewhere, {a: markers[b], b: markers[a]})  # swapped: nothing passes the check
    assert load_captures(written[2], markers=elsewhere).demos == []
    atomic.write_json(elsewhere, markers)
    result = load_captures(written[2], markers=elsewhere)
    assert len(result.demos) == 4 and not any("markers.json" in n for n in result.reports[0].notes)


def test_unknown_capture_options_are_refused(written):
    with pytest.raises(InputError, match="^unknown capture option: .*sharpness"):
        load_captures(written[2], sharpness=3)
