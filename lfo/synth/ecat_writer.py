"""Write ECAT ``files.param`` sessions in the "3-D markers only" schema of the real files.

The layout copies ``../shared/data/ecat/SlideAround/Session1/files.param``: ``<session name
length>``, ``<objects no>`` with one ``Annotator.GlyphBoxObject`` per block (``<markers3d>``,
``<marker frame glyphSize="5">``, ``<face><bounding>`` 12 numbers ``<code>`` 25 bits
``"0 ,1 ,..."``), the table as an ``Annotator.PolygonObject`` with flat corner lists, and
``<annotations>`` (``<duration startFrame endFrame />``, ``<text>``, empty ``<refs />``,
``<events />``, ``<link />``). Numbers are written as the capture tool's floats were (seven
significant digits, depth in millimetres comes out as e.g. ``1.259``), missing depth as
``-inf`` (the converted files) or ``-∞`` (the native ones). The file is UTF-8 with a
byte-order mark and is written atomically.

:func:`session_tree` builds the document with ElementTree (the reference);
:func:`session_text` writes the same bytes several times faster for this one fixed schema
(the bulk is numbers and bits; names and sentences go through the XML escapes), and the tests
check that the two agree.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np

from lfo.capture.ecat import BLOCK_SHAPE, POLYGON_SHAPE
from lfo.utils import atomic

BOM = b"\xef\xbb\xbf"
DECLARATION = '<?xml version="1.0" encoding="utf-8"?>\n'


@dataclass
class BlockRecord:
    """All faces recorded of one block: row ``i`` is one face seen in frame ``frames[i]``."""

    name: str
    frames: np.ndarray  # (F,) int, non-decreasing
    corners: np.ndarray  # (F, 4, 3) camera metres (may hold -inf)
    codes: np.ndarray  # (F, 25) bits


@dataclass
class AnnotationRecord:
    """One annotation: inclusive frame span and the sentence exactly as written."""

    id: str
    start: int
    end: int
    text: str


@dataclass
class SessionRecord:
    """Everything one ``files.param`` holds."""

    name: str
    length: int
    blocks: list[BlockRecord]
    table: list[tuple[int, np.ndarray]]  # (frame, (K, 3) corners in camera coordinates)
    annotations: list[AnnotationRecord] = field(default_factory=list)


def format_numbers(values: np.ndarray, inf_token: str = "-inf") -> list[str]:
    """Numbers as the capture tool wrote them: 7 significant digits; -inf as ``inf_token``."""
    out = [f"{v:.7g}" for v in np.asarray(values, float).ravel().tolist()]
    if inf_token != "-inf":
        out = [inf_token if s == "-inf" else s for s in out]
    return out


def _block_attrs(i: int, name: str) -> dict[str, str]:
    return {"id": f"o{i + 2}", "name": name, "objectType": "3D", "generate": "TRACKED", "semanticType": "",
            "shape": BLOCK_SHAPE}


def _table_attrs(n_blocks: int) -> dict[str, str]:
    return {"id": f"o{n_blocks + 2}", "name": "table", "objectType": "3D", "generate": "MANUAL", "semanticType": "",
            "shape": POLYGON_SHAPE}


def session_tree(session: SessionRecord, inf_token: str = "-inf") -> ET.Element:
    """The ``<session>`` element of ``session`` (indented like the real files)."""
    root = ET.Element("session", {"name": session.name, "length": str(int(session.length))})
    objects = ET.SubElement(root, "objects", {"no": str(len(session.blocks) + 1)})
    for i, block in enumerate(session.blocks):
        obj = ET.SubElement(objects, "object", _block_attrs(i, block.name))
        m3d = ET.SubElement(obj, "markers3d")
        numbers = format_numbers(block.corners, inf_token)
        bits = np.asarray(block.codes, int).astype(str)
        frames = np.asarray(block.frames, int)
        marker, current = None, None
        for row, frame in enumerate(frames.tolist()):
            if frame != current:
                marker = ET.SubElement(m3d, "marker", {"frame": str(frame), "glyphSize": "5"})
                current = frame
            face = ET.SubElement(marker, "face")
            ET.SubElement(face, "bounding").text = ",".join(numbers[12 * row: 12 * row + 12])
            ET.SubElement(face, "code").text = " ,".join(bits[row]) + " "
    table = ET.SubElement(objects, "object", _table_attrs(len(session.blocks)))
    m3d = ET.SubElement(table, "markers3d")
    for frame, corners in session.table:
        ET.SubElement(m3d, "marker", {"frame": str(int(frame))}).text = ",".join(format_numbers(corners, inf_token))
    annotations = ET.SubElement(root, "annotations")
    for ann in session.annotations:
        el = ET.SubElement(annotations, "annotation", {"id": ann.id})
        ET.SubElement(el, "duration", {"startFrame": str(int(ann.start)), "endFrame": str(int(ann.end))})
        ET.SubElement(el, "text").text = ann.text
        for tag in ("refs", "events", "link"):
            ET.SubElement(el, tag)
    ET.indent(root, space="  ")
    return root


_ATTR_ESCAPES = {'"': "&quot;", "\r": "&#13;", "\n": "&#10;", "\t": "&#09;"}  # as ElementTree writes them


def _attrs(attrib: dict[str, str]) -> str:
    return "".join(f' {k}="{escape(str(v), _ATTR_ESCAPES)}"' for k, v in attrib.items())




def session_text(session: SessionRecord, inf_token: str = "-inf") -> str:
    """The ``<session>`` document as text: the bytes :func:`session_tree` serialises to, faster."""
    out = [f'<session{_attrs({"name": session.name, "length": str(int(session.length))})}>\n',
           f'  <objects no="{len(session.blocks) + 1}">\n']
    for i, block in enumerate(session.blocks):
        out.append(f"    <object{_attrs(_block_attrs(i, block.name))}>\n")
        frames = np.asarray(block.frames, int).tolist()
        if not frames:
            out.append("      <markers3d />\n    </object>\n")
            continue
        out.append("      <markers3d>\n")
        numbers = format_numbers(block.corners, inf_token)
        code_text: dict[bytes, str] = {}
        codes = np.asarray(block.codes, np.uint8)
        current = None
        for row, frame in enumerate(frames):
            if frame != current:
                if current is not None:
                    out.append("        </marker>\n")
                out.append(f'        <marker frame="{frame}" glyphSize="5">\n')
                current = frame
            key = codes[row].tobytes()
            if key not in code_text:
                code_text[key] = " ,".join(str(int(b)) for b in codes[row]) + " "
            out.append(f"          <face>\n            <bounding>{','.join(numbers[12 * row: 12 * row + 12])}"
                       f"</bounding>\n            <code>{code_text[key]}</code>\n          </face>\n")
        out.append("        </marker>\n      </markers3d>\n    </object>\n")
    out.append(f"    <object{_attrs(_table_attrs(len(session.blocks)))}>\n")
    if session.table:
        out.append("      <markers3d>\n")
        for frame, corners in session.table:
            out.append(f'        <marker frame="{int(frame)}">{",".join(format_numbers(corners, inf_token))}</marker>\n')
        out.append("      </markers3d>\n")
    else:
        out.append("      <markers3d />\n")
    out.append("    </object>\n  </objects>\n")
    if session.annotations:
        out.append("  <annotations>\n")
        for ann in session.annotations:
            out.append(f"    <annotation{_attrs({'id': ann.id})}>\n"
                       f'      <duration startFrame="{int(ann.start)}" endFrame="{int(ann.end)}" />\n'
                       f"      <text>{escape(ann.text)}</text>\n      <refs />\n      <events />\n      <link />\n"
                       "    </annotation>\n")
        out.append("  </annotations>\n")
    else:
        out.append("  <annotations />\n")
    out.append("</session>")
    return "".join(out)


def write_session(path: str | os.PathLike, session: SessionRecord, inf_token: str = "-inf") -> Path:
    """Write ``session`` to ``path`` (a ``files.param``), UTF-8 with BOM, atomically.

    Args:
        path: target file; its folder is created.
        session: what to write.
        inf_token: how missing depth is spelled: ``-inf`` (converted files) or ``-∞`` (native).

    Returns:
        The path written.
    """
    path = Path(path)
    text = DECLARATION + session_text(session, inf_token) + "\n"
    atomic.write_bytes(path, BOM + text.encode("utf-8"))
    return path
