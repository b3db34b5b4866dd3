#!/usr/bin/env python
"""Generate the ArUco face textures and the markers file of the two cubes.

``python scripts/make_marker_textures.py`` writes ``assets/mjcf/cube/assets/marker_<id>.png``
(one per cube face) and ``assets/mjcf/cube/markers.json`` (ids per block and face, their
25-bit codes). Deterministic: rerunning it reproduces the committed files byte for byte.

A face image is white with the marker centred; the marker (black border included) covers
``GLYPH_SIDE / BLOCK_SIZE`` of the face side, as the real cubes' glyphs do (about 0.0875 m on a
0.1524 m face). A coloured band at the face's edge tells the two blocks apart in clips and
leaves a white quiet zone around the marker for detection.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CUBE_DIR = ROOT / "assets" / "mjcf" / "cube"

BLOCK_SIZE = 0.1524
DICTIONARY = "DICT_5X5_50"
CELL_PX = 20                    # pixels per marker cell; the marker is 7 cells (5 bits + border)
MARKER_PX = 7 * CELL_PX         # 140 px
FACE_PX = 244                   # 140 / 244 * 0.1524 = 0.0874 m: the real glyph side
BAND_PX = 30                    # coloured band at the face edge; 22 px white quiet zone remain
FACES = ("right", "left", "up", "down", "front", "back")  # MuJoCo cube-texture order: +x -x +y -y +z -z
BLOCKS = (("A", (255, 170, 60)), ("B", (70, 150, 255)))  # name, band colour (RGB)


def face_image(dictionary, marker_id: int, colour: tuple[int, int, int]) -> np.ndarray:
    """One face texture (FACE_PX square RGB): coloured band, white quiet zone, marker."""
    img = np.full((FACE_PX, FACE_PX, 3), 255, np.uint8)
    img[:BAND_PX], img[-BAND_PX:], img[:, :BAND_PX], img[:, -BAND_PX:] = colour, colour, colour, colour
    marker = cv2.aruco.generateImageMarker(dictionary, marker_id, MARKER_PX, borderBits=1)
    o = (FACE_PX - MARKER_PX) // 2
    img[o:o + MARKER_PX, o:o + MARKER_PX] = marker[..., None]
    return img


def code_bits(marker: np.ndarray) -> str:
    """The 5x5 data bits of a generated marker, row-major, '1' = white cell."""
    cells = marker[CELL_PX // 2::CELL_PX, CELL_PX // 2::CELL_PX][1:6, 1:6]
    return "".join("1" if v > 127 else "0" for v in cells.ravel())


def write_textures(cube_dir: Path = CUBE_DIR) -> list[Path]:
    """Write the 12 face textures and ``markers.json`` into ``cube_dir``; return the files."""
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, DICTIONARY))
    out = cube_dir / "assets"
    out.mkdir(parents=True, exist_ok=True)
    blocks = []
    for b, (name, colour) in enumerate(BLOCKS):
        ids = {face: 6 * b + f for f, face in enumerate(FACES)}
        codes = {}
        for face, marker_id in ids.items():
            img = face_image(dictionary, marker_id, colour)
            cv2.imwrite(str(out / f"marker_{marker_id}.png"), cv2.cvtColor(img, cv2.COLOR_RGB2BGR),
                        [cv2.IMWRITE_PNG_COMPRESSION, 9])
            codes[str(marker_id)] = code_bits(cv2.aruco.generateImageMarker(dictionary, marker_id, MARKER_PX, borderBits=1))
        blocks.append({"name": name, "faces": ids, "codes": codes, "band_rgb": list(colour)})
    meta = {
        "format": "lfo.markers/1",
        "dictionary": DICTIONARY,
        "block_size": BLOCK_SIZE,
        "glyph_side": round(MARKER_PX / FACE_PX * BLOCK_SIZE, 6),
        "faces": "MuJoCo cube-texture order: right=+x left=-x up=+y down=-y front=+z back=-z (cube body frame)",
        "blocks": blocks,
    }
    (cube_dir / "markers.json").write_text(json.dumps(meta, indent=1) + "\n", encoding="utf-8")
    return sorted(out.glob("marker_*.png")) + [cube_dir / "markers.json"]


def main() -> int:
    files = write_textures()
    print(f"wrote {len(files) - 1} textures to {CUBE_DIR / 'assets'} and {CUBE_DIR / 'markers.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
