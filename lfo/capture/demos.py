"""Captured sessions -> demonstrations on the table plane (``lfo.trajectory/1`` with frames).

Per session: read (:mod:`lfo.capture.ecat`), fit the table frame (:mod:`~lfo.capture.table_frame`),
project every block (:mod:`~lfo.capture.projection`), clean (:mod:`~lfo.capture.cleaning`),
place the table square over the data, then cut each annotation span with ``margin`` frames
before and after (progress targets: 0 before the span, 1 after it). Where the margin after a
span shows the next take (the mover has come to rest, then leaves), the scene is held at the
take's end from there on (:mod:`~lfo.capture.margins`).

The sentence names the mover ("Slide <subject> <prep> <object>"); it is used as given, and the
*salience* check (does the subject move more than the object inside the span?) only flags and
counts disagreements — the original re-chose roles by salience every 5 frames and corrupted its
relative features.

Problems that spoil one annotation or one session, rather than the whole input, are skipped
with a warning counted in the session's report: an empty span, an unknown action sentence, a
block never seen (e.g. all its faces infinite).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Callable

import numpy as np

from lfo.capture import margins
from lfo.capture.cleaning import CleaningParams, clean_blocks
from lfo.capture.ecat import EcatSession, find_sessions, read_session
from lfo.capture.projection import ProjectionParams, load_markers, project_block
from lfo.capture.results import CaptureResult, SessionCapture, SessionReport  # noqa: F401  (their home before)
from lfo.capture.table_frame import TableFrame, fit_table_frame
from lfo.core.actions import parse_sentence, sentence_for
from lfo.core.angles import wrap_quarter
from lfo.core.constants import BLOCK_SIZE, FPS
from lfo.core.demonstration import Demonstration
from lfo.core.frame_runs import mostly_filled, runs
from lfo.utils.errors import InputError

MARKERS_FILE = "markers.json"


def session_key(path: Path) -> str:
    """``<Action folder>/<Session folder>`` of a ``files.param`` (e.g. ``SlidePast/Session1``)."""
    folder = path.parent
    return f"{folder.parent.name}/{folder.name}" if folder.parent.name else folder.name


def find_markers(path: Path) -> Path | None:
    """The nearest ``markers.json`` in ``path``'s folder or an ancestor (up to 3 levels)."""
    here = path if path.is_dir() else path.parent
    for folder in [here, *list(here.parents)[:3]]:
        if (folder / MARKERS_FILE).is_file():
            return folder / MARKERS_FILE
    return None


def salience(poses: np.ndarray) -> np.ndarray:
    """How much each block moves over ``poses`` (T, 2, 3): largest distance from its first pose."""
    d = np.linalg.norm(poses[:, :, :2] - poses[:1, :, :2], axis=2)
    return d.max(axis=0)


def static_jitter(poses: np.ndarray, static: int) -> tuple[float, float]:
    """(position std in metres, yaw circular std in degrees) of the static block over ``poses``."""
    xy = poses[:, static, :2]
    pos = float(np.sqrt(((xy - xy.mean(0)) ** 2).sum(1).mean()))
    r = abs(np.mean(np.exp(4j * poses[:, static, 2])))
    yaw = math.degrees(math.sqrt(max(-2 * math.log(max(r, 1e-12)), 0.0)) / 4)
    return pos, yaw


def span_frames(demo: Demonstration) -> np.ndarray:
    """The frames of ``demo`` inside its annotation span (without the margins)."""
    a = demo.source["span"][0] - demo.source["frame0"]
    b = demo.source["span"][1] - demo.source["frame0"]
    return demo.frames[max(a, 0):b + 1]


def object_displacement(poses: np.ndarray, static: int, edge: int = 10) -> float:
    """Net move of the static block: its mean over the last ``edge`` frames minus the first ``edge``.

    A few centimetres means the performer really moved the "static" block (it happens in the real
    captures: both cubes slid towards each other); that is motion, not measurement jitter.
    """
    xy = poses[:, static, :2]
    return float(np.linalg.norm(xy[-edge:].mean(0) - xy[:edge].mean(0)))


def process_session(path: Path, margin: int = 15, prototypes: dict[str, list[np.ndarray]] | None = None,
                    projection: ProjectionParams = ProjectionParams(),
                    cleaning: CleaningParams = CleaningParams(), hold_next_take: bool = True,
                    ) -> tuple[list[Demonstration], SessionReport, SessionCapture | None]:
    """Read, project, clean and cut one session (see the module docstring)."""
    session = read_session(path)
    key = session_key(session.path)
    report = SessionReport(key, faces_dropped=session.dropped_faces, notes=list(session.notes))
    frame = fit_table_frame([p for _, p in session.table])
    names = session.names
    length = max([session.length] + [int(b.frames.max()) + 1 for b in session.blocks.values() if len(b.frames)])
    raw = {}
    for name, track in session.blocks.items():
        own = None if prototypes is None else prototypes.get(name)
        other = None if prototypes is None else [c for k, v in prototypes.items() if k != name for c in v]
        if prototypes is not None and own is None:
            report.notes.append(f"block {name!r} has no glyph prototypes: codes not checked")
        bp = project_block(track, frame, length, own, other, projection)
        report.faces_rejected += bp.faces_rejected
        raw[name] = bp.poses
    unseen = [n for n in names if not np.isfinite(raw[n][:, 0]).any()]
    if unseen:
        report.skipped = len(session.annotations)
        report.notes.append(f"block(s) {', '.join(map(repr, unseen))} never seen: "
                            f"{len(session.annotations)} annotation(s) skipped")
        return [], report, None
    cleaned = {}
    for name, res in clean_blocks({n: raw[n] for n in names}, cleaning).items():
        cleaned[name] = res
        report.frames_filled += res.filled
        report.flicker_rejected += res.flicker
        report.gaps_rerouted += res.rerouted
        report.frames_cleared += res.cleared
    poses = np.stack([cleaned[n].poses for n in names], axis=1)  # (L, B, 3)
    seen = np.stack([cleaned[n].seen for n in names], axis=1)  # (L, B)
    placed = _place_table(frame, poses, session)
    poses = poses.copy()
    poses[:, :, :2] -= frame.to_table(placed.origin)[:2]  # same axes, origin moved onto the table centre
    frame = placed
    demos = []
    for ann in session.annotations:
        demo = _cut(ann, session, names, poses, seen, frame, margin, report, key, hold_next_take)
        if demo is not None:
            demos.append(demo)
            report.mostly_filled += mostly_filled(demo)
    report.demonstrations = len(demos)
    report.frames = int(sum(len(d.frames) for d in demos))
    return demos, report, SessionCapture(key, names, poses, frame)


def _place_table(frame: TableFrame, poses: np.ndarray, session: EcatSession) -> TableFrame:
    """Place the table square over the polygon and every block footprint (conservative: any yaw)."""
    r = BLOCK_SIZE / math.sqrt(2)
    xy = poses[:, :, :2].reshape(-1, 2)
    pts = np.concatenate([xy + [dx, dy] for dx in (-r, r) for dy in (-r, r)])
    poly = np.concatenate([frame.to_table(p)[:, :2] for _, p in session.table])
    return frame.placed(pts, poly)


def _cut(ann, session: EcatSession, names: list[str], poses: np.ndarray, seen: np.ndarray, frame: TableFrame, margin: int,
         report: SessionReport, key: str, hold_next_take: bool = True) -> Demonstration | None:
    where = f"annotation {ann.id} ({ann.text!r})"
    try:
        action, subj, obj = parse_sentence(ann.text, names)
    except InputError as exc:
        report.skipped += 1
        report.notes.append(f"{where} skipped: {exc.message}")
        return None
    length = len(poses)
    start, end = max(ann.start, 0), min(ann.end, length - 1)
    if end <= start:
        report.skipped += 1
        report.notes.append(f"{where} skipped: empty span [{ann.start}, {ann.end}]")
        return None
    pair = [subj, obj] if len(names) > 2 else [0, 1]
    pair.sort()
    moving = pair.index(subj)
    a, b = max(0, start - margin), min(length - 1, end + margin)
    frames = poses[a:b + 1][:, pair].copy()
    filled = ~seen[a:b + 1][:, pair]
    frames[:, :, 2] = wrap_quarter(frames[:, :, 2])
    held = None
    if hold_next_take:
        frames, held = margins.hold_next_take(frames, moving, end - a, BLOCK_SIZE, FPS)
        if held is not None:
            report.frames_held += len(frames) - held
    sal = salience(poses[start:end + 1][:, pair])
    if sal[moving] <= sal[1 - moving]:
        report.salience_disagreements += 1
        report.notes.append(f"{where}: the object moves more than the subject "
                            f"({sal[1 - moving]:.3f} m vs {sal[moving]:.3f} m)")
    sel = [names[i] for i in pair]
    return Demonstration(
        start=frames[0].copy(), action=action, sentence=sentence_for(action, sel[moving], sel[1 - moving]),
        block_size=BLOCK_SIZE, table=tuple(float(v) for v in frame.extent), moving=moving, frames=frames,
        fps=FPS, source={"session": key, "annotation": ann.id, "span": [int(ann.start), int(ann.end)],
                         "frame0": int(a), "text": ann.text, **({} if held is None else {"held_from": int(a + held)}),
                         "filled": {names[i]: runs(filled[:, k]) for k, i in enumerate(pair)}},
        names=sel,
    )


def load_captures(path: str | os.PathLike, margin: int = 15, markers: str | os.PathLike | None = None,
                  smooth: int = CleaningParams.smooth, max_speed: float = CleaningParams.max_speed,
                  progress: Callable | None = None, reroute: bool = CleaningParams.reroute, hold_next_take: bool = True,
                  clear: bool = CleaningParams.clear, **opts) -> CaptureResult:
    """Every session under ``path`` -> demonstrations in the table frame.

    Args:
        path: a ``files.param``, a session folder, or a folder searched recursively; or the
            15-class recordings (``*.xml``, :mod:`lfo.capture.recordings`), read as closer /
            away / past demonstrations (the options below are the ECAT sessions').
        margin: frames kept before and after each annotation span.
        markers: glyph prototypes file; default: the nearest ``markers.json`` beside or above the
            sessions; where none is found the glyph codes are not checked (a note says so).
        smooth: moving-average window in frames (0 = none).
        max_speed: m/s above which a single-frame jump is flicker.
        progress: optional wrapper for the session iterator (e.g. ``tqdm``).
        reroute: refill gaps during which a block went round the other one hidden behind it
            (:mod:`lfo.capture.occlusion`).
        clear: move unseen frames out of the other cube's footprint (:func:`lfo.capture.occlusion.clear_of`).
        hold_next_take: in the margin after a span, hold the scene at the take's end once the
            mover has come to rest and then left (the next take's start; :mod:`lfo.capture.margins`).
        **opts: ``ProjectionParams`` fields (``max_code_errors``, ``outlier_distance``, ...).

    Returns:
        The demonstrations (session order, then annotation order) and one report per session.

    Raises:
        InputError: no sessions, a malformed session file, or a bad option.
    """
    path = Path(path)
    if margin < 0:
        raise InputError(f"margin={margin}: expected frames >= 0")
    from lfo.capture.recordings import is_recordings, load_recordings

    if is_recordings(path):  # the 15-class recordings: whole sessions, on their support plane
        return load_recordings(path, progress)
    sessions = find_sessions(path)
    mpath = Path(markers) if markers else find_markers(path)
    prototypes = load_markers(mpath) if mpath else None
    try:
        projection = ProjectionParams(**opts)
    except TypeError as exc:
        raise InputError(f"unknown capture option: {exc}") from None
    cleaning = CleaningParams(max_speed=float(max_speed), smooth=int(smooth), reroute=bool(reroute), clear=bool(clear))
    result = CaptureResult([], [])
    for p in (progress(sessions) if progress else sessions):
        demos, report, cap = process_session(p, margin, prototypes, projection, cleaning, bool(hold_next_take))
        if prototypes is None:
            report.notes.append("no markers.json found: glyph codes not checked")
        result.demos += demos
        result.reports.append(report)
        if cap is not None:
            result.sessions.append(cap)
    return result
