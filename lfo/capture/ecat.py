"""Reader for ECAT ``files.param`` capture sessions (native and "3-D markers only").

The file is UTF-8 XML, with or without a byte-order mark: ``<session name length>`` holding
``<objects>`` (glyph blocks with per-frame ``<markers3d>`` faces, the hand-drawn table
polygon, a body rig in native files) and ``<annotations>`` (frame span + sentence). See
``../shared/data/README.md``.

What the reader tolerates, and how:

- ``∞``/``-∞``/``inf``/NaN corners (depth missing at a pixel): the face carries no usable 3-D
  data; it is dropped and counted in ``dropped_faces``.
- Frames in which a block was not seen are simply absent (cleaning fills them later).
- Referenced rig/video files that are not beside the session: a note, never a failure.
- Unknown elements and attributes are ignored; 2-D pixel markers are not read.

Structural problems (malformed XML, a root that is not ``<session>``, no table polygon,
fewer than two glyph blocks) raise :class:`~lfo.utils.errors.InputError` naming the file.

The 3-D data are kept as arrays per block (``frames``, ``corners``, ``codes``) so that the
projection runs vectorised; :attr:`BlockTrack.faces` gives the per-frame view of the contract.
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path, PureWindowsPath

import numpy as np

from lfo.core import limits
from lfo.utils.errors import InputError

SESSION_FILE = "files.param"
BLOCK_SHAPE = "Annotator.GlyphBoxObject"
POLYGON_SHAPE = "Annotator.PolygonObject"
RIG_SHAPE = "Annotator.RigObject"
CODE_BITS = 25
_MARKERS_2D = re.compile(rb"<markers>.*?</markers>", re.S)


@dataclass
class Face:
    """One glyph seen in one frame: 4 corners (camera metres) and its 25 bits as read."""

    corners: np.ndarray  # (4, 3)
    code: np.ndarray | None = None  # (25,) uint8, row-major, 1 = white


@dataclass
class BlockTrack:
    """All usable faces of one block: row ``i`` is one face seen in frame ``frames[i]``.

    Attributes:
        name: the block's name in the session (e.g. ``"Shell"``).
        frames: (F,) int frame of each face, non-decreasing.
        corners: (F, 4, 3) float glyph corners in camera coordinates (metres), all finite.
        codes: (F, 25) int8 glyph bits as read, -1 where the code was missing or malformed.
        dropped: faces dropped for non-finite or malformed corners.
    """

    name: str
    frames: np.ndarray
    corners: np.ndarray
    codes: np.ndarray
    dropped: int = 0

    @property
    def faces(self) -> dict[int, list[Face]]:
        """Per-frame faces (the contract's view; built on demand)."""
        out: dict[int, list[Face]] = {}
        for f, c, code in zip(self.frames.tolist(), self.corners, self.codes):
            out.setdefault(f, []).append(Face(c, None if code[0] < 0 else code.astype(np.uint8)))
        return out

    @property
    def seen_frames(self) -> np.ndarray:
        """Sorted unique frames in which the block has at least one usable face."""
        return np.unique(self.frames)


@dataclass
class Annotation:
    """One annotated performance: inclusive frame span and its sentence (whitespace trimmed)."""

    id: str
    start: int
    end: int
    text: str


@dataclass
class EcatSession:
    """One parsed ``files.param``; see the module docstring."""

    path: Path
    name: str
    length: int
    blocks: dict[str, BlockTrack]
    table: list[tuple[int, np.ndarray]]
    annotations: list[Annotation]
    notes: list[str] = field(default_factory=list)
    dropped_faces: int = 0

    @property
    def names(self) -> list[str]:
        """Block names in file order (block index 0, 1, ...)."""
        return list(self.blocks)


def session_file(path: str | os.PathLike) -> Path:
    """The ``files.param`` for ``path`` (the file itself or its folder); InputError if absent."""
    path = Path(path)
    if path.is_dir():
        path = path / SESSION_FILE
    if not path.is_file():
        raise InputError("no such session file (expected a files.param or a folder holding one)", path)
    return path


def find_sessions(path: str | os.PathLike) -> list[Path]:
    """All ``files.param`` under ``path`` (a folder, searched recursively, or one file), sorted.

    Raises InputError if the path does not exist or holds no session.
    """
    path = Path(path)
    if not path.exists():
        raise InputError("no such file or folder", path)
    if path.is_file():
        return [path]
    found = sorted(p for p in path.rglob(SESSION_FILE) if p.is_file())
    if not found:
        raise InputError(f"no ECAT sessions found (no {SESSION_FILE} under this folder)", path)
    return found


def read_session(path: str | os.PathLike) -> EcatSession:
    """Parse one ECAT session.

    Args:
        path: a ``files.param`` or the folder that holds it.

    Returns:
        The session, blocks in file order.

    Raises:
        InputError: malformed XML, wrong root element, no table polygon, fewer than two blocks.
    """
    path = session_file(path)
    # 2-D pixel markers are not used: skip parsing them (keeping line numbers for error messages).
    data = _MARKERS_2D.sub(lambda m: b"\n" * m.group().count(b"\n"), path.read_bytes())
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        line, col = exc.position
        raise InputError(f"malformed XML at line {line} column {col}: {str(exc).split(':')[0]}", path) from None
    if root.tag != "session":
        raise InputError(f"root element is <{root.tag}>, expected <session>", path)
    notes: list[str] = []
    blocks: dict[str, BlockTrack] = {}
    table: list[tuple[int, np.ndarray]] | None = None
    referenced = [el.text.strip() for el in root.iterfind("files/file") if el.text and el.text.strip()]
    for obj in root.iterfind("objects/object"):
        shape, name = obj.get("shape", ""), obj.get("name", obj.get("id", "?"))
        if shape == BLOCK_SHAPE:
            if name in blocks:
                raise InputError(f"two blocks are named {name!r}", path)
            blocks[name] = _read_block(obj, name, path)
        elif shape == POLYGON_SHAPE and (table is None or name.lower() == "table"):
            table = _read_polygon(obj, path, notes)
        elif shape == RIG_SHAPE or obj.get("semanticType") == "bodyRig":
            referenced += [obj.get(k) for k in ("source", "sourceScheme") if obj.get(k)]
            notes.append(f"body rig {name!r} not used")
    absent = sorted({PureWindowsPath(r).name for r in referenced} - {p.name for p in path.parent.iterdir()})
    if absent:
        notes.append(f"referenced files absent: {', '.join(absent)}")
    if table is None or not table:
        raise InputError(f"no table polygon (expected an object shape=\"{POLYGON_SHAPE}\" with <markers3d>)", path)
    if len(blocks) < 2:
        raise InputError(f"found {len(blocks)} glyph block(s), expected two (shape=\"{BLOCK_SHAPE}\")", path)
    try:
        length = int(root.get("length", "0"))
    except ValueError:
        raise InputError(f"session length {root.get('length')!r} is not an integer", path) from None
    _frame_number(length, "session length", path)
    annotations = [_read_annotation(a, i, path) for i, a in enumerate(root.iterfind("annotations/annotation"))]
    dropped = sum(b.dropped for b in blocks.values())
    if dropped:
        notes.append(f"{dropped} faces dropped (non-finite or malformed corners)")
    return EcatSession(path, root.get("name", path.parent.name), length, blocks, table, annotations, notes, dropped)


def _read_block(obj: ET.Element, name: str, path: Path) -> BlockTrack:
    """All faces of one block's ``<markers3d>``, parsed in bulk into arrays."""
    frames, boxes, codes = [], [], []
    for m3d in obj.iterfind("markers3d"):
        for marker in m3d.iterfind("marker"):
            try:
                frame = int(marker.get("frame", ""))
            except ValueError:
                msg = f"block {name!r}: marker frame {marker.get('frame')!r} is not an integer"
                raise InputError(msg, path) from None
            _frame_number(frame, f"block {name!r}: marker frame", path)
            for face in marker.iterfind("face"):
                frames.append(frame)
                boxes.append(face.findtext("bounding") or "")
                codes.append(face.findtext("code") or "")
    n = len(frames)
    frames_a = np.asarray(frames, dtype=np.int64)
    corners = np.full((n, 12), np.nan)
    good = np.fromiter((b.count(",") == 11 for b in boxes), bool, n)
    if good.any():
        # One C-speed conversion for the whole block; faces with the wrong count stay NaN (dropped).
        text = ",".join(b for b, g in zip(boxes, good) if g).replace("∞", "inf")
        try:
            corners[good] = np.array(text.split(","), dtype=float).reshape(-1, 12)
        except ValueError:  # a non-number somewhere: parse face by face
            for i in np.flatnonzero(good):
                try:
                    corners[i] = np.array(boxes[i].replace("∞", "inf").split(","), dtype=float)
                except ValueError:
                    pass
    with np.errstate(invalid="ignore"):
        usable = np.isfinite(corners).all(axis=1) & (np.abs(corners) <= limits.MAX_COORD).all(axis=1)
    code_a = _parse_codes(codes)
    order = np.argsort(frames_a[usable], kind="stable")
    return BlockTrack(
        name=name, frames=frames_a[usable][order], corners=corners[usable].reshape(-1, 4, 3)[order],
        codes=code_a[usable][order], dropped=int(n - usable.sum()),
    )


def _parse_codes(codes: list[str]) -> np.ndarray:
    """Glyph bits ``"1 ,0 ,..."`` -> (F, 25) int8; rows that are not 25 bits become -1."""
    out = np.full((len(codes), CODE_BITS), -1, dtype=np.int8)
    if not codes:
        return out
    cleaned = [c.replace(",", "").replace(" ", "").strip() for c in codes]
    ok = np.fromiter((len(c) == CODE_BITS and not c.strip("01") for c in cleaned), bool, len(cleaned))
    if ok.any():
        buf = "".join(c for c, g in zip(cleaned, ok) if g).encode("ascii")
        out[ok] = (np.frombuffer(buf, dtype=np.uint8) - ord("0")).reshape(-1, CODE_BITS)
    return out


def _read_polygon(obj: ET.Element, path: Path, notes: list[str]) -> list[tuple[int, np.ndarray]]:
    """The table polygon's 3-D corner lists, one per annotated frame; non-finite corners dropped."""
    out = []
    for marker in obj.iterfind("markers3d/marker"):
        try:
            frame = int(marker.get("frame", ""))
            values = np.array((marker.text or "").replace("∞", "inf").split(","), dtype=float)
        except ValueError:
            raise InputError(f"table marker frame {marker.get('frame')!r}: expected x,y,z numbers", path) from None
        _frame_number(frame, "table marker frame", path)
        with np.errstate(invalid="ignore"):
            if np.any(np.abs(values[np.isfinite(values)]) > limits.MAX_COORD):
                raise InputError(f"table marker frame {frame}: a corner beyond {limits.MAX_COORD:g} m "
                                 f"from the camera (docs/limits.md)", path)
        if values.size % 3:
            raise InputError(f"table marker frame {frame}: {values.size} numbers is not a list of x,y,z corners", path)
        pts = values.reshape(-1, 3)
        finite = np.isfinite(pts).all(axis=1)
        if not finite.all():
            notes.append(f"table frame {frame}: {int((~finite).sum())} non-finite corners ignored")
        if finite.sum() >= 3:
            out.append((frame, pts[finite]))
    return out


def _read_annotation(el: ET.Element, i: int, path: Path) -> Annotation:
    dur = el.find("duration")
    try:
        start, end = int(dur.get("startFrame")), int(dur.get("endFrame"))  # type: ignore[union-attr]
    except (AttributeError, TypeError, ValueError):
        raise InputError(f"annotation {el.get('id', i)}: expected <duration startFrame=N endFrame=M>", path) from None
    for frame in (start, end):
        _frame_number(frame, f"annotation {el.get('id', i)}: frame", path)
    return Annotation(el.get("id", f"a{i + 1}"), start, end, " ".join((el.findtext("text") or "").split()))


def _frame_number(frame: int, what: str, path: Path) -> int:
    """A frame number (or session length) within ``[0, limits.MAX_SESSION_FRAMES]``, checked before any
    per-frame array is made: one marker at frame 30,000,000 would otherwise allocate gigabytes."""
    if not 0 <= frame <= limits.MAX_SESSION_FRAMES:
        raise InputError(f"{what} {frame} is outside [0, {limits.MAX_SESSION_FRAMES}] (docs/limits.md)", path)
    return frame
