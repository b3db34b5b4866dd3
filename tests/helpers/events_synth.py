"""Generated ecat_learning XML files for the events tests (never copies of shared data)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
LEARNING = REPO.parent / "shared" / "data" / "ecat_learning"
BLOCK = 0.1524
GLYPH = 0.085
UP = np.array([0.0, 0.95, -0.3]) / np.linalg.norm([0.0, 0.95, -0.3])
EX = np.array([1.0, 0.0, 0.0])
EY = np.cross(UP, EX)  # towards the camera
ORIGIN = np.array([0.0, -0.35, 1.5])


def to_camera(x, y, h):
    """Table-frame point(s) -> camera coordinates."""
    return ORIGIN + np.multiply.outer(x, EX) + np.multiply.outer(y, EY) + np.multiply.outer(h, UP)


def face_corners(x: float, y: float) -> np.ndarray:
    """The camera-facing glyph of a cube at table (x, y): 4 corners (4, 3) in camera coordinates."""
    c = to_camera(x, y + BLOCK / 2, BLOCK / 2)
    g = GLYPH / 2
    return np.array([c - g * EX - g * UP, c - g * EX + g * UP, c + g * EX + g * UP, c + g * EX - g * UP])


def rig(hand_xy, hand_h: float = BLOCK / 2) -> np.ndarray:
    """13 joints: neck, then left (shoulder, elbow, wrist, hand, tip, thumb), then right; the left hand acts."""
    joints = np.zeros((13, 3))
    body = to_camera(0.0, -0.6, 0.5)
    joints[:] = body
    joints[1:7] = np.linspace(to_camera(-0.2, -0.6, 0.45), to_camera(hand_xy[0], hand_xy[1], hand_h), 6)
    joints[4] = to_camera(hand_xy[0], hand_xy[1], hand_h)
    joints[7:13] = to_camera(0.3, -0.6, 0.1)  # the idle right hand, far from the blocks
    return joints


def session_frames(prep: str, rng: np.random.Generator, n: int = 60, noise: float = 0.002):
    """A push of block 0 'To' (towards) or 'From' (away from) block 1: rig (n,13,3), glyphs (n,2,4,3)."""
    b1 = np.array([0.0, 0.0]) + rng.normal(0, 0.05, 2)
    ang = rng.uniform(0, 2 * np.pi)
    d = np.array([np.cos(ang), np.sin(ang)])
    near, far = 1.6 * BLOCK, 4.5 * BLOCK
    start, end = (b1 + far * d, b1 + near * d) if prep == "To" else (b1 + near * d, b1 + far * d)
    t = np.clip((np.arange(n) - 10) / (n - 20), 0, 1)
    b0 = start + np.outer(t, end - start)
    motion = (end - start) / np.linalg.norm(end - start)
    hand = b0 - motion * BLOCK * 0.7
    rigs = np.stack([rig(h) for h in hand]) + rng.normal(0, noise, (n, 13, 3))
    glyphs = np.stack([[face_corners(*p), face_corners(*b1)] for p in b0]) + rng.normal(0, noise, (n, 2, 4, 3))
    return rigs, glyphs


def _fmt(a: np.ndarray) -> str:
    return ",".join(f"{v:.6g}" for v in np.asarray(a).ravel())


def write_xml(path: Path, sessions: list[tuple[str, np.ndarray, np.ndarray, list[tuple[int, int, str]]]],
              bom: bool = False) -> Path:
    """Write an ecat_learning file: sessions = (name, rig (T,13,3), glyphs (T,2,4,3), [(start, end, label)])."""
    out = ["<?xml version='1.0' encoding='utf-8'?>", "<project>"]
    for name, rigs, glyphs, events in sessions:
        out.append(f'<session name="{name}"><data>')
        for i in range(len(rigs)):
            out.append(f'<frame no="{i}"><o type="rig">{_fmt(rigs[i])}</o>'
                       + "".join(f'<o type="glyph">{_fmt(g)}</o>' for g in glyphs[i]) + "</frame>")
        out.append("</data><events>")
        out += [f'<event start="{s}" end="{e}">{lab}</event>' for s, e, lab in events]
        out.append("</events></session>")
    out.append("</project>")
    data = "\n".join(out).encode("utf-8")
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + data)
    return path


LABELS = {"To": "Subject,Theme,Object,pushes,To", "From": "Subject,Theme,Object,pushes,From"}


def synthetic_file(path: Path, prep: str, n_sessions: int, seed: int, n: int = 60) -> Path:
    """One class file of ``n_sessions`` synthetic pushes, windows of 20 frames every 5."""
    rng = np.random.default_rng(seed)
    sessions = []
    for k in range(n_sessions):
        rigs, glyphs = session_frames(prep, rng, n)
        events = [(s, s + 20, LABELS[prep]) for s in range(0, n - 19, 5)]
        sessions.append((f"push{prep.lower()}{k}", rigs, glyphs, events))
    return write_xml(path, sessions)


