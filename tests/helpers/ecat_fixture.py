"""Tiny ECAT sessions with exactly known poses, written into a test's tmp_path.

A fixed camera looks at a 5 ft table from one side; each block shows its top face and the side
face that looks most towards the camera, with glyph corners computed exactly (no noise) so the
projection's result can be checked to the millimetre. Options switch on the real files'
quirks: byte-order mark, native layout (2-D markers, a body rig whose files are absent,
``∞`` depth), unknown elements, trailing spaces.
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from lfo.core.constants import BLOCK_SIZE, GLYPH_SIDE, TABLE_SIDE

NAMES = ("Shell", "Stella Artois")
CAMERA_T = np.array([0.2, -1.3, 0.8])  # camera centre in the table frame


def camera_rotation() -> np.ndarray:
    """(3, 3) camera -> table: columns are the camera's x (right), y (down), z (view) axes."""
    z = -CAMERA_T / np.linalg.norm(CAMERA_T)
    x = np.cross(z, [0, 0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=1)


def to_camera(p_table: np.ndarray) -> np.ndarray:
    """Table-frame points (..., 3) -> camera coordinates."""
    return (np.asarray(p_table) - CAMERA_T) @ camera_rotation()


def glyph_codes(seed: int = 3) -> dict[str, list[str]]:
    """Two random asymmetric 25-bit codes per block (as in markers.json)."""
    rng = np.random.default_rng(seed)
    return {name: ["".join(map(str, rng.integers(0, 2, 25))) for _ in range(2)] for name in NAMES}


def write_markers(path: Path, seed: int = 3) -> Path:
    codes = glyph_codes(seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({n: {str(10 * i + k): c for k, c in enumerate(cs)} for i, (n, cs) in enumerate(codes.items())}))
    return path


def top_face(pose) -> np.ndarray:
    """(4, 3) table-frame glyph corners of the top face of a block at ``pose``."""
    x, y, th = pose
    h = GLYPH_SIDE / 2
    c, s = math.cos(th), math.sin(th)
    local = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
    xy = local @ np.array([[c, s], [-s, c]]) + [x, y]
    return np.column_stack([xy, np.full(4, BLOCK_SIZE)])


def side_face(pose) -> np.ndarray:
    """(4, 3) glyph corners of the side face that looks most towards the camera."""
    x, y, th = pose
    dirs = [np.array([math.cos(th + k * math.pi / 2), math.sin(th + k * math.pi / 2)]) for k in range(4)]
    to_cam = CAMERA_T[:2] - [x, y]
    n = max(dirs, key=lambda d: d @ to_cam)
    t = np.array([-n[1], n[0]])
    centre = np.array([x + n[0] * BLOCK_SIZE / 2, y + n[1] * BLOCK_SIZE / 2, BLOCK_SIZE / 2])
    h = GLYPH_SIDE / 2
    t3, z3 = np.array([*t, 0.0]), np.array([0, 0, 1.0])
    return np.stack([centre - h * t3 + h * z3, centre + h * t3 + h * z3, centre + h * t3 - h * z3, centre - h * t3 - h * z3])


def default_poses(length: int = 90) -> np.ndarray:
    """(L, 2, 3): block 0 slides from (-0.4, -0.2) to (0.1, 0.2) over frames 20-60, turning 0.3 rad; block 1 rests."""
    t = np.clip((np.arange(length) - 20) / 40, 0, 1)
    poses = np.zeros((length, 2, 3))
    poses[:, 0, 0] = -0.4 + 0.5 * t
    poses[:, 0, 1] = -0.2 + 0.4 * t
    poses[:, 0, 2] = 0.1 + 0.3 * t
    poses[:, 1] = [0.3, 0.25, -0.2]
    return poses


def write_session(folder: Path, poses: np.ndarray | None = None, *, bom: bool = True, native: bool = False,
                  annotations=None, unseen: dict[int, list[int]] | None = None, infinite: dict[int, list[int]] | None = None,
                  table: bool = True, root: str = "session", extra: bool = False, side_only: bool = False,
                  names=NAMES, seed: int = 3) -> Path:
    """Write ``folder/files.param``; return its path.

    Args:
        poses: (L, 2, 3) true table-frame poses (default :func:`default_poses`).
        bom: start the file with a UTF-8 byte-order mark.
        native: native layout (2-D markers, a rig object, absent referenced files, ``∞`` depth).
        annotations: list of (start, end, text); default one "Slide Shell toward Stella Artois ".
        unseen: block index -> frames in which that block has no face at all.
        infinite: block index -> frames in which its top face has an infinite corner.
        table: write the table polygon.
        root: the root element's tag.
        extra: add unknown elements and attributes.
        side_only: write only side faces.
    """
    poses = default_poses() if poses is None else np.asarray(poses)
    unseen, infinite = unseen or {}, infinite or {}
    codes = glyph_codes(seed)
    if annotations is None:
        annotations = [(20, 60, f"Slide {names[0]} toward {names[1]} ")]
    sess = ET.Element(root, {"name": folder.name, "length": str(len(poses))})
    if native:
        files = ET.SubElement(sess, "files")
        for f in ("bodyScheme.xml", "rgb_1.avi", "rig_1.xml"):
            ET.SubElement(files, "file").text = f
    objects = ET.SubElement(sess, "objects", {"no": "3"})
    if native:
        ET.SubElement(objects, "object", {"id": "o1", "name": "Performer 1", "semanticType": "bodyRig",
                                          "shape": "Annotator.RigObject", "source": "rig_1.xml", "sourceScheme": "bodyScheme.xml"})
    inf = "-∞" if native else "-inf"
    for b, name in enumerate(names):
        obj = ET.SubElement(objects, "object", {"id": f"o{b + 2}", "name": name, "objectType": "3D",
                                                "shape": "Annotator.GlyphBoxObject", **({"colour": "7"} if extra else {})})
        if native:
            m2 = ET.SubElement(obj, "markers")
            mk = ET.SubElement(m2, "marker", {"type": "LOCATION", "frame": "0", "glyphSize": "5"})
            face = ET.SubElement(mk, "face")
            ET.SubElement(face, "bounding").text = "859,654,915,637,916,694,862,712"
            ET.SubElement(face, "code").text = " ,".join("0" * 25)
        m3 = ET.SubElement(obj, "markers3d")
        for f in range(len(poses)):
            if f in unseen.get(b, []):
                continue
            mk = ET.SubElement(m3, "marker", {"frame": str(f), "glyphSize": "5"})
            faces = [] if side_only else [(top_face(poses[f, b]), codes[name][0], 1)]
            faces.append((side_face(poses[f, b]), codes[name][1], 3))
            for k, (corners, code, rot) in enumerate(faces):
                face = ET.SubElement(mk, "face")
                cam = to_camera(corners)
                nums = [f"{v:.7g}" for v in cam.ravel()]
                if k == 0 and f in infinite.get(b, []):
                    nums[:3] = [inf] * 3
                ET.SubElement(face, "bounding").text = ",".join(nums)
                bits = np.rot90(np.array(list(code), int).reshape(5, 5), rot)
                if native:
                    bits = bits.T
                ET.SubElement(face, "code").text = " ,".join(map(str, bits.ravel())) + " "
                if extra:
                    ET.SubElement(face, "confidence").text = "0.9"
    if table:
        obj = ET.SubElement(objects, "object", {"id": "o4", "name": "table", "shape": "Annotator.PolygonObject"})
        m3 = ET.SubElement(obj, "markers3d")
        h = TABLE_SIDE / 2
        square = np.array([[-h, -h, 0], [h, -h, 0], [h, h, 0], [-h, h, 0]])
        for f in (0, len(poses) - 1):
            ET.SubElement(m3, "marker", {"frame": str(f)}).text = ",".join(f"{v:.7g}" for v in to_camera(square).ravel())
    anns = ET.SubElement(sess, "annotations")
    for i, (s, e, text) in enumerate(annotations):
        a = ET.SubElement(anns, "annotation", {"id": f"a{i + 1}"})
        ET.SubElement(a, "duration", {"startFrame": str(s), "endFrame": str(e)})
        ET.SubElement(a, "text").text = text
        for tag in ("refs", "events", "link"):
            ET.SubElement(a, tag)
    if extra:
        ET.SubElement(sess, "futureThing", {"x": "1"}).text = "ignored"
    ET.indent(sess)
    text = '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(sess, encoding="unicode")
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "files.param"
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.encode("utf-8"))
    return path
