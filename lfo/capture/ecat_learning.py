"""Reader for the 15-class manner x path event recordings (``ecat_learning/*.xml``).

One file per class (``pushto.xml``, ...): ``<project>`` holds ``<session name>``s, each with
``<data>`` (``<frame no>`` elements holding one ``<o type="rig">`` = 13 joints x (x,y,z) and two
``<o type="glyph">`` = 4 corners x (x,y,z) of one visible face of each block, Kinect camera
coordinates) and ``<events>`` (``<event start end>`` labels of ~20-frame windows in the slot form
``Subject,Theme,Object,Verb,Prep``, ``None`` for an empty slot).

The reader is tolerant in the same way as the capture reader: a byte-order mark, non-finite
coordinates (``∞``, ``-∞``, ``NaN``: that face or rig frame is dropped), missing frames (kept as
NaN rows in the dense arrays), unknown elements (ignored, noted) and bad event labels (skipped,
noted). Malformed or truncated XML, a wrong root element or a file with no sessions raise
:class:`InputError` naming the file.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lfo.utils.errors import InputError

#: The five slots of an event label, in the files' order.
SLOTS: tuple[str, ...] = ("Subject", "Theme", "Object", "Verb", "Prep")
#: Number of rig joints per frame (Kinect v2 upper body subset).
N_JOINTS = 13
#: Rig joint indices of the two hands (left, right): joint order neck, then per side
#: shoulder, elbow, wrist, hand, hand tip, thumb (left side first).
HAND_JOINTS: tuple[int, int] = (4, 10)
#: Blocks (glyph objects) per frame.
N_BLOCKS = 2

_KNOWN_FRAME_CHILDREN = {"o"}
_KNOWN_SESSION_CHILDREN = {"data", "events"}


@dataclass(frozen=True)
class EventWindow:
    """One labelled window: frames ``[start, end)`` of its session and the five slot labels."""

    start: int
    end: int
    slots: tuple[str, str, str, str, str]

    @property
    def label(self) -> str:
        """The label as written in the file (``Subject,Theme,Object,pushes,To``)."""
        return ",".join(self.slots)


@dataclass
class LearningSession:
    """One recorded session of one event class.

    Attributes:
        file: the XML file it came from.
        name: the session's ``name`` attribute (unique within a file, not across files).
        rig: (T, 13, 3) joint positions, camera metres; NaN where the rig is missing.
        glyphs: (T, 2, 4, 3) visible-face corners of each block; NaN where missing/unusable.
        events: the labelled windows, in file order.
        notes: what was tolerated (dropped faces, gaps, unknown elements, bad labels).
    """

    file: Path
    name: str
    rig: np.ndarray
    glyphs: np.ndarray
    events: list[EventWindow] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def length(self) -> int:
        """Number of frames (dense, including gaps)."""
        return int(self.rig.shape[0])

    @property
    def key(self) -> str:
        """A session id unique across files: ``<file stem>/<name>``."""
        return f"{self.file.stem}/{self.name}"


def _floats(text: str | None) -> np.ndarray:
    """Parse ``a,b,c,...`` into float64; ``∞``/``-∞``/``NaN``/garbage become non-finite."""
    if not text:
        return np.zeros(0)
    out = []
    for tok in text.replace("\u221e", "inf").split(","):
        tok = tok.strip()
        try:
            out.append(float(tok))
        except ValueError:
            out.append(math.nan)
    return np.asarray(out, dtype=np.float64)


def _parse_root(path: Path) -> ET.Element:
    try:
        raw = path.read_bytes()
    except IsADirectoryError as exc:
        raise InputError("is a folder; expected an ecat_learning XML file", path) from exc
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as exc:
        raise InputError(f"malformed or truncated XML ({exc}); expected a <project> of <session>s", path) from exc
    if root.tag != "project":
        raise InputError(f"root element is <{root.tag}>, expected <project>", path)
    return root


def _read_frames(data: ET.Element, notes: list[str]) -> tuple[np.ndarray, np.ndarray]:
    frames: dict[int, tuple[np.ndarray, list[np.ndarray]]] = {}
    unknown: set[str] = set()
    bad_no = dropped_faces = dropped_rig = 0
    for fr in data:
        if fr.tag != "frame":
            unknown.add(fr.tag)
            continue
        try:
            no = int(fr.get("no", ""))
        except ValueError:
            bad_no += 1
            continue
        if no < 0:
            bad_no += 1
            continue
        rig = np.full((N_JOINTS, 3), np.nan)
        faces: list[np.ndarray] = []
        for o in fr:
            kind = o.get("type")
            if o.tag not in _KNOWN_FRAME_CHILDREN or kind not in ("rig", "glyph"):
                unknown.add(f"{o.tag}[type={kind}]")
                continue
            vals = _floats(o.text)
            if kind == "rig":
                if vals.size == N_JOINTS * 3:
                    rig = vals.reshape(N_JOINTS, 3)
                    if not np.isfinite(rig).all():  # keep finite joints; NaN the rest
                        rig = np.where(np.isfinite(rig).all(axis=1, keepdims=True), rig, np.nan)
                else:
                    dropped_rig += 1
            else:
                if vals.size == 12 and np.isfinite(vals).all():
                    faces.append(vals.reshape(4, 3))
                else:
                    faces.append(np.full((4, 3), np.nan))
                    dropped_faces += 1
        frames[no] = (rig, faces)
    length = (max(frames) + 1) if frames else 0
    rigs = np.full((length, N_JOINTS, 3), np.nan)
    glyphs = np.full((length, N_BLOCKS, 4, 3), np.nan)
    extra_faces = 0
    for no, (rig, faces) in frames.items():
        rigs[no] = rig
        for b, face in enumerate(faces[:N_BLOCKS]):
            glyphs[no, b] = face
        extra_faces += max(0, len(faces) - N_BLOCKS)
    gaps = length - len(frames)
    if gaps:
        notes.append(f"{gaps} missing frame(s) kept as gaps")
    if dropped_faces:
        notes.append(f"{dropped_faces} face(s) with non-finite or wrong-size corners dropped")
    if dropped_rig:
        notes.append(f"{dropped_rig} rig(s) with wrong joint count dropped")
    if extra_faces:
        notes.append(f"{extra_faces} extra glyph face(s) beyond {N_BLOCKS} per frame ignored")
    if bad_no:
        notes.append(f"{bad_no} frame(s) without a valid 'no' ignored")
    if unknown:
        notes.append(f"unknown elements ignored: {', '.join(sorted(unknown))}")
    return rigs, glyphs


def _read_events(events: ET.Element | None, length: int, notes: list[str]) -> list[EventWindow]:
    out: list[EventWindow] = []
    if events is None:
        return out
    bad = clipped = 0
    for ev in events:
        if ev.tag != "event":
            continue
        parts = [p.strip() for p in (ev.text or "").split(",")]
        try:
            start, end = int(ev.get("start", "")), int(ev.get("end", ""))
        except ValueError:
            bad += 1
            continue
        if len(parts) != len(SLOTS) or not all(parts):
            bad += 1
            continue
        s, e = max(0, start), min(end, length)
        if (s, e) != (start, end):
            clipped += 1
        if e - s < 2:
            bad += 1
            continue
        out.append(EventWindow(s, e, tuple(parts)))  # type: ignore[arg-type]
    if bad:
        notes.append(f"{bad} event(s) with a bad label or span skipped")
    if clipped:
        notes.append(f"{clipped} event span(s) clipped to the recorded frames")
    return out


def read_file(path: str | os.PathLike) -> list[LearningSession]:
    """Read one ``ecat_learning`` XML file.

    Sessions without usable frames are skipped (noted on no session, since they have none);
    a file in which no session has frames raises.

    Args:
        path: a ``<class>.xml`` file.

    Returns:
        The file's sessions in file order.

    Raises:
        InputError: missing file, malformed/truncated XML, wrong root, or no sessions with data.
    """
    path = Path(path)
    if not path.exists():
        raise InputError("no such file", path)
    root = _parse_root(path)
    sessions: list[LearningSession] = []
    for s in root.iter("session"):
        notes: list[str] = []
        unknown = {c.tag for c in s} - _KNOWN_SESSION_CHILDREN
        if unknown:
            notes.append(f"unknown elements ignored: {', '.join(sorted(unknown))}")
        data = s.find("data")
        if data is None or len(data) == 0:
            continue
        rig, glyphs = _read_frames(data, notes)
        if rig.shape[0] == 0:
            continue
        events = _read_events(s.find("events"), rig.shape[0], notes)
        sessions.append(LearningSession(path, s.get("name") or f"session{len(sessions)}", rig, glyphs, events, notes))
    if not sessions:
        raise InputError("no <session> with frames found; expected <project><session><data><frame>...", path)
    return sessions


def find_files(path: str | os.PathLike) -> list[Path]:
    """The ``*.xml`` files at ``path`` (a file, or a folder searched non-recursively), sorted."""
    path = Path(path)
    if path.is_file():
        return [path]
    if not path.is_dir():
        raise InputError("no such file or folder; expected an ecat_learning XML file or a folder of them", path)
    files = sorted(path.glob("*.xml"))
    if not files:
        raise InputError("folder holds no *.xml files; expected ecat_learning class files", path)
    return files


def read_sessions(path: str | os.PathLike) -> list[LearningSession]:
    """Read every session of a file or of a folder of class files (sorted by file name)."""
    out: list[LearningSession] = []
    for f in find_files(path):
        out.extend(read_file(f))
    return out
