"""The 15-class recordings as demonstrations of closer / away / past, on their support plane.

Other people, other manners: ``ecat_learning`` holds whole performances of "to", "from" and
"past" (push, pull, roll, self-roll, self-slide). Each session with a path relation becomes one
demonstration of the matching action (To -> closer, From -> away, Past -> past) in the
``lfo.trajectory/1`` form of the captures: the blocks' footprints on the plane that
:mod:`lfo.capture.event_scene` reconstructs (origin at the blocks, x along the camera's x),
every frame of the session, the span = the windows labelled with the path relation.

Which block is the mover: the labels' slots (``Subject,Theme,Object,Verb,Prep``) name a Theme
and an Object, but which glyph is which does not follow the slot positions consistently (in
the hand classes the block the positions call Theme is the one that stays, in the self classes
it is the one that moves), so the block that moves most over the span is the mover and the
other the static block; the labels are kept in ``source`` beside it. The manner (push, pull,
roll, self-roll, self-slide) is kept too, and which frames of each block were seen or filled.

A recording stops where the performance does (its labelled windows end within 3 frames of the
file's last frame), so a take would end with the cube still sliding, where a captured take has
its margin of frames after the span (``margin``, 15, as :func:`lfo.capture.demos.load_captures`).
The scene at the recording's last frame is held for the frames of that margin the file lacks:
they are counted as filled frames of both blocks and ``source["held_from"]`` says where the hold
starts, as for a capture's next take (:mod:`lfo.capture.margins`).

A session that cannot be used (no window with a path relation, a block never seen, neither
block moving over the span) is skipped with a counted warning in its report.
"""

from __future__ import annotations

import os
from collections import Counter
from pathlib import Path

import numpy as np

from lfo.capture.ecat_learning import LearningSession, read_sessions
from lfo.capture.event_scene import scene_tracks
from lfo.capture.results import CaptureResult, SessionReport
from lfo.core.actions import sentence_for
from lfo.core.angles import wrap_quarter
from lfo.core.constants import BLOCK_SIZE, FPS
from lfo.core.demonstration import Demonstration
from lfo.core.frame_runs import mostly_filled, runs

#: Frames after the span a take keeps (the captures' default ``margin``).
MARGIN = 15

#: The path relation of a label -> the action it performs.
PREPOSITIONS: dict[str, str] = {"To": "closer", "From": "away", "Past": "past"}
#: The manner of each recording class (its file name without the preposition).
MANNERS = ("selfslide", "selfroll", "push", "pull", "roll")
#: Names of the two blocks (the recordings do not name them).
NAMES = ("block 0", "block 1")
#: A mover that moves less than this over the span (metres) does not perform anything.
MIN_MOTION = 0.05


def manner_of(session: LearningSession) -> str:
    """The manner of the session's class file (``pushto`` -> ``push``), or ``?``."""
    stem = session.file.stem.lower()
    return next((m for m in MANNERS if stem.startswith(m)), "?")


def recording_demo(session: LearningSession, block_size: float = BLOCK_SIZE,
                   margin: int = MARGIN) -> tuple[Demonstration | None, str]:
    """One session as a demonstration, or (None, why it cannot be used); the last scene held for
    the part of ``margin`` frames after the span that the recording lacks."""
    path = [e for e in session.events if e.slots[4] in PREPOSITIONS]
    if not path:
        return None, "no window labelled with a path relation (To, From, Past)"
    prep = Counter(e.slots[4] for e in path).most_common(1)[0][0]
    action = PREPOSITIONS[prep]
    tracks, _ = scene_tracks(session, block_size)
    lost = [NAMES[b] for b in range(2) if not tracks.seen[:, b].any()]
    if lost:
        return None, f"{', '.join(lost)} never seen"
    length = len(tracks.blocks)
    s0 = max(0, min(e.start for e in path))
    s1 = min(length - 1, max(e.end for e in path) - 1)
    if s1 <= s0:
        return None, f"empty span [{s0}, {s1}]"
    span = tracks.blocks[s0:s1 + 1, :, :2]
    motion = np.linalg.norm(span - span[:1], axis=2).max(axis=0)
    if motion.max() < MIN_MOTION:
        return None, f"neither block moves over the span (at most {motion.max():.3f} m)"
    moving = int(np.argmax(motion))
    frames = tracks.blocks.copy()
    frames[:, :, 2] = wrap_quarter(frames[:, :, 2])
    seen = tracks.seen.copy()
    hold = max(0, s1 + int(margin) + 1 - length)
    if hold:
        frames = np.concatenate([frames, np.repeat(frames[-1:], hold, axis=0)])
        seen = np.concatenate([seen, np.zeros((hold, 2), bool)])
    label = Counter(e.label for e in path).most_common(1)[0][0]
    source = {
        "session": session.key, "annotation": prep.lower(), "span": [int(s0), int(s1)], "frame0": 0,
        "recording": session.file.name, "manner": manner_of(session), "verb": path[0].slots[3], "slots": label,
        "motion_m": [round(float(v), 4) for v in motion],
        "filled": {NAMES[b]: runs(~seen[:, b]) for b in range(2)},
        **({"held_from": int(length)} if hold else {}),
    }
    demo = Demonstration(
        start=frames[0].copy(), action=action, sentence=sentence_for(action, NAMES[moving], NAMES[1 - moving]),
        block_size=block_size, moving=moving, frames=frames, fps=FPS, source=source, names=list(NAMES))
    return demo, ""


def is_recordings(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a 15-class recording (``*.xml``) or a folder holding them and no ECAT session."""
    p = Path(path)
    if p.is_file():
        return p.suffix.lower() == ".xml"
    return p.is_dir() and any(p.rglob("*.xml")) and not any(p.rglob("files.param"))


def load_recordings(path: str | os.PathLike, progress=None):
    """Every usable session under ``path`` as a demonstration, with one report per recording file.

    Returns a :class:`lfo.capture.demos.CaptureResult`; a report's ``skipped`` counts the file's
    sessions that could not be used, each with its reason in ``notes``.
    """
    sessions = read_sessions(path)
    result = CaptureResult([], [])
    reports: dict[str, SessionReport] = {}
    for s in (progress(sessions) if progress else sessions):
        report = reports.setdefault(s.file.stem, SessionReport(s.file.stem))
        report.notes += [f"{s.key}: {n}" for n in s.notes]
        demo, why = recording_demo(s) if s.events else (None, "no labelled windows")
        if demo is None:
            report.skipped += 1
            report.notes.append(f"{s.key} skipped: {why}")
            continue
        result.demos.append(demo)
        report.demonstrations += 1
        report.frames += len(demo.frames)
        report.frames_filled += int(sum(e - a + 1 for r in demo.source["filled"].values() for a, e in r))
        report.mostly_filled += mostly_filled(demo)
    result.reports = list(reports.values())
    return result
