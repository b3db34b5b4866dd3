"""Synthetic capture sessions: a scripted performer seen through a Kinect-like camera.

``generate_dataset(out_dir)`` writes ``out_dir/<Action>/Session<k>/files.param`` (the ECAT
"3-D markers only" schema, readable by :func:`lfo.capture.ecat.read_session`) for each of the
five actions, with a ``truth.json`` beside each file that holds the true per-frame table poses
and the performances, and a ``markers.json`` (the glyph prototypes) at the top, where the
capture reader looks for it. Sessions hold at most 20 performances, as the real ones do.
It is the embedded default data set (:mod:`lfo.synth.default_data`) and a fixture for tests.

    python -m lfo.synth out=DIR n=20 seed=0 mode=geometric

``mode=geometric`` (the default) writes glyph corners straight from the camera model;
``mode=rendered`` is for the 3-D scene (``lfo.synth.rgbd.render_session``), which renders
RGB-D frames and detects the glyphs in them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from lfo.core.actions import ACTIONS, parse_action, sentence_for
from lfo.core.constants import BLOCK_SIZE, FPS, TABLE_SIDE
from lfo.core.frame_runs import runs, runs_to_mask
from lfo.synth.ecat_writer import AnnotationRecord, BlockRecord, SessionRecord, write_session
from lfo.synth.kinect import KinectCamera, Observation, load_markers
from lfo.synth.performer import SHARED, STYLES, ScriptedSession, Style, perform_session
from lfo.utils import atomic
from lfo.utils.errors import InputError

TRUTH_FORMAT = "lfo.synth-truth/1"
DATASET_FORMAT = "lfo.synth-dataset/1"
#: Session folder per action, as in ``../shared/data/ecat``.
ACTION_FOLDERS: dict[str, str] = {
    "closer": "SlideToward", "away": "SlideAway", "next_to": "SlideNext", "past": "SlidePast", "around": "SlideAround",
}
#: The two real cubes, in the order the real files list them.
NAMES: tuple[str, str] = ("Shell", "Stella Artois")
#: Most performances in one session (the real sessions hold 10-22).
SESSION_SIZE = 20
MODES = ("geometric", "rendered")
TABLE_ANNOTATION_SIGMA = 0.003  # metres: how precisely a person clicks the table's corners


@dataclass
class SyntheticSession:
    """One simulated session: the truth, the camera and what it recorded."""

    key: str
    action: str
    names: tuple[str, str]
    script: ScriptedSession
    camera: KinectCamera
    observations: list[Observation]
    table: list[tuple[int, np.ndarray]]
    annotations: list[AnnotationRecord]
    inf_token: str
    block_size: float = BLOCK_SIZE
    table_side: float = TABLE_SIDE
    seen_frames: list[np.ndarray] | None = None  # set when another recorder wrote the file


    @property
    def length(self) -> int:
        return len(self.script.poses)

    def record(self) -> SessionRecord:
        """The ECAT content of this session."""
        blocks = [BlockRecord(o.name, o.frames, o.corners, o.codes) for o in self.observations]
        return SessionRecord(self.key.split("/")[-1], self.length, blocks, self.table, self.annotations)

    def seen(self) -> list[np.ndarray]:
        """Per block, (T,) bool: at least one usable face (finite, no flicker) in the frame."""
        if self.seen_frames is not None:
            return [np.asarray(m, bool) for m in self.seen_frames]
        out = []
        for o in self.observations:
            mask = np.zeros(self.length, bool)
            mask[o.frames[~o.missing_depth & ~o.flicker]] = True
            out.append(mask)
        return out

    def truth(self) -> dict:
        """The ``lfo.synth-truth/1`` object written beside the session."""
        h = self.table_side / 2
        anns = []
        for ann, perf in zip(self.annotations, self.script.performances):
            anns.append({"id": ann.id, "start": ann.start, "end": ann.end, "text": ann.text,
                         "sentence": " ".join(ann.text.split()), **perf.to_json()})
        seen = self.seen()
        if self.seen_frames is not None:  # another recorder (the 3-D renderer) wrote the file
            noise = {"recorder": "rendered", "frames_unseen": {n: int((~m).sum()) for n, m in zip(self.names, seen)}}
        else:
            noise = {
                "recorder": "geometric",
                "faces": int(sum(len(o.frames) for o in self.observations)),
                "missing_depth": int(sum(o.missing_depth.sum() for o in self.observations)),
                "flicker": int(sum(o.flicker.sum() for o in self.observations)),
                "frames_unseen": {n: int((~m).sum()) for n, m in zip(self.names, seen)},
                "inf_token": self.inf_token,
            }
        return {
            "format": TRUTH_FORMAT, "session": self.key, "action": self.action, "names": list(self.names),
            "length": self.length, "fps": FPS, "block_size": self.block_size, "table_side": self.table_side,
            "table": [-h, -h, h, h],
            "camera": {"position": self.camera.position.round(6).tolist(),
                       "rotation": self.camera.rotation.round(8).tolist(),
                       "note": "rotation: camera -> table; columns = camera x (left), y (up), z (view) axes"},
            "poses": self.script.poses.round(6).tolist(),
            "annotations": anns,
            "seen": {n: runs(m) for n, m in zip(self.names, seen)},
            "lifted": {n: runs(self.script.lifted[:, i]) for i, n in enumerate(self.names)},
            "noise": noise,
        }


def simulate_session(action: str, n: int, rng: np.random.Generator, key: str | None = None,
                     names: tuple[str, str] = NAMES, markers: dict | None = None,
                     style: Style = SHARED) -> SyntheticSession:
    """Script, film and annotate one session of ``n`` performances of ``action``.

    Args:
        action: one of :data:`lfo.core.actions.ACTIONS` (aliases accepted).
        n: performances in the session.
        rng: the session's random generator.
        key: ``<Action folder>/<Session>`` (default ``<folder>/Session1``).
        names: the two blocks (their glyphs come from ``markers``).
        markers: glyph prototypes per block (default: the two real cubes').
        style: the performer's style (:class:`lfo.synth.performer.Style`).

    Returns:
        The simulated session (nothing written yet).
    """
    action = parse_action(action)
    markers = markers or load_markers()
    camera = KinectCamera.random(rng)
    script = perform_session(action, n, rng, in_view=camera.block_in_view, camera_xy=camera.ground_xy, style=style)
    poses = script.poses
    observations = [
        camera.observe(name, poses[:, i], poses[:, 1 - i], rng, markers, hand=script.hand[:, i],
                       hidden=script.lifted[:, i])
        for i, name in enumerate(names)
    ]
    h = TABLE_SIDE / 2
    corners = np.array([[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]])  # corner 0 -> 1 = +x
    later = rng.choice(np.arange(1, len(poses)), size=int(rng.integers(1, 3)), replace=False)
    table_frames = [0] + sorted(later.tolist())  # the annotator re-drew the table now and then
    table = [(f, np.round(camera.to_camera(corners) + rng.normal(0, TABLE_ANNOTATION_SIGMA, corners.shape), 7))
             for f in table_frames]
    annotations = []
    for k, perf in enumerate(script.performances):
        text = sentence_for(action, names[perf.moving], names[1 - perf.moving])
        if rng.random() < 0.3:
            text += " "  # some real annotations end with a space
        annotations.append(AnnotationRecord(f"a{k + 1}", perf.start, perf.end, text))
    inf_token = "-∞" if rng.random() < 0.5 else "-inf"
    key = key or f"{ACTION_FOLDERS[action]}/Session1"
    return SyntheticSession(key, action, tuple(names), script, camera, observations, table, annotations, inf_token)


def write_synthetic_session(folder: str | Path, session: SyntheticSession) -> Path:
    """Write ``files.param`` and ``truth.json`` into ``folder``; return the ``files.param``."""
    folder = Path(folder)
    path = write_session(folder / "files.param", session.record(), session.inf_token)
    atomic.write_json(folder / "truth.json", session.truth(), indent=None)
    return path


def session_counts(n_per_action: int) -> list[int]:
    """Performances per session: sessions of :data:`SESSION_SIZE`, the remainder last."""
    full, rest = divmod(int(n_per_action), SESSION_SIZE)
    return [SESSION_SIZE] * full + ([rest] if rest else [])


def _seen_in_file(path: Path, session: SyntheticSession) -> list[np.ndarray]:
    """Per block, the frames in which the written session holds a finite face."""
    from lfo.capture.ecat import read_session

    blocks = read_session(path).blocks
    out = []
    for name in session.names:
        mask = np.zeros(session.length, bool)
        if name in blocks:
            mask[blocks[name].frames[(blocks[name].frames >= 0) & (blocks[name].frames < session.length)]] = True
        out.append(mask)
    return out


def _renderer() -> Callable:
    """:func:`lfo.synth.rgbd.render_session`, imported only when asked for: it loads MuJoCo and OpenGL."""
    from lfo.synth.rgbd import render_session

    return render_session


def style_named(name: str) -> Style:
    """The performer called ``name``: ``shared`` or one of :data:`lfo.synth.performer.STYLES`."""
    if name == "shared":
        return SHARED
    if name not in STYLES:
        raise InputError(f"style={name!r}: expected shared or one of {', '.join(sorted(STYLES))}")
    return STYLES[name]


def generate_dataset(out_dir: str | Path, n_per_action: int = 20, seed: int = 0, mode: str = "geometric",
                     actions: Iterable[str] = ACTIONS, progress: Callable | None = None,
                     style: str = "shared") -> list[Path]:
    """Generate synthetic sessions for each action into ``out_dir``.

    Args:
        out_dir: target folder (created); ``<Action>/Session<k>/`` folders go inside.
        n_per_action: performances per action (split into sessions of at most 20).
        seed: the data set is a pure function of (seed, n_per_action, mode).
        mode: ``geometric`` (camera model) or ``rendered`` (needs ``lfo.synth.rgbd.render_session``,
            called as ``render_session(session, folder, rng)`` and returning the ``files.param``).
        actions: which actions (default all five).
        progress: optional wrapper around the session iterator (e.g. ``tqdm``).
        style: the performer: ``shared`` (the shared performer of the real captures) or one of
            :data:`lfo.synth.performer.STYLES`; a style other than ``shared`` also seeds apart.

    Returns:
        The ``files.param`` paths written, in action then session order.

    Raises:
        InputError: a bad ``n_per_action``, ``mode`` or action name.
    """
    if mode not in MODES:
        raise InputError(f"mode={mode!r}: expected one of {', '.join(MODES)}")
    if int(n_per_action) < 1:
        raise InputError(f"n={n_per_action}: expected at least one performance per action")
    performer = style_named(style)
    render = _renderer() if mode == "rendered" else None
    actions = [parse_action(a) for a in actions]
    out_dir = Path(out_dir)
    markers = load_markers()
    atomic.write_json(out_dir / "markers.json", markers)
    jobs = [(a, k, n) for a in actions for k, n in enumerate(session_counts(n_per_action), start=1)]
    written = []
    for action, k, n in (progress(jobs) if progress else jobs):
        entropy = [int(seed), ACTIONS.index(action), k] + ([] if style == "shared" else [sorted(STYLES).index(style) + 1])
        rng = np.random.default_rng(entropy)
        key = f"{ACTION_FOLDERS[action]}/Session{k}"
        session = simulate_session(action, n, rng, key=key, markers=markers, style=performer)
        folder = out_dir / key
        if render is not None:
            path = Path(render(session, folder, rng))
            session.seen_frames = _seen_in_file(path, session)
            atomic.write_json(folder / "truth.json", session.truth(), indent=None)
        else:
            path = write_synthetic_session(folder, session)
        written.append(path)
    atomic.write_json(out_dir / "dataset.json", {
        "format": DATASET_FORMAT, "seed": int(seed), "n_per_action": int(n_per_action), "mode": mode,
        "actions": actions, **({} if style == "shared" else {"style": style, "performer": performer.to_json()}), "sessions": [p.parent.relative_to(out_dir).as_posix() for p in written],
    })
    return written


@dataclass
class RoundTrip:
    """How demonstrations read back from synthetic sessions compare with the truth.

    Position errors (metres) and yaw errors (radians, mod pi/2) are per frame and block, over
    the frames in which the block had at least one usable face; ``is_moving`` says whether the
    entry is the demonstration's moving block; ``wrong`` lists annotations whose action, mover
    or span came back different; ``missing`` those not read back at all.
    """

    position: np.ndarray
    yaw: np.ndarray
    is_moving: np.ndarray
    wrong: list[str]
    missing: list[str]

    def summary(self, role: str | None = None) -> dict:
        """Medians, 95th percentiles and maxima (mm, degrees), and shares within 1 cm / 2 degrees.

        ``role``: ``"moving"`` or ``"static"`` to summarise one block of each demonstration.
        """
        keep = np.ones(len(self.position), bool) if role is None else (self.is_moving == (role == "moving"))
        pos, yaw = self.position[keep] * 1000, np.degrees(self.yaw[keep])
        return {
            "frames": int(len(pos)),
            "position_mm": {"median": float(np.median(pos)), "p95": float(np.percentile(pos, 95)),
                            "max": float(pos.max()), "within_10mm": float((pos <= 10).mean())},
            "yaw_deg": {"median": float(np.median(yaw)), "p95": float(np.percentile(yaw, 95)),
                        "max": float(yaw.max()), "within_2deg": float((yaw <= 2).mean())},
            "annotations_wrong": len(self.wrong), "annotations_missing": len(self.missing),
        }


def compare_to_truth(demos: list, root: str | Path) -> RoundTrip:
    """Compare captured demonstrations (``lfo.capture.demos.load_captures(root).demos``) with
    the ``truth.json`` files under ``root``.

    Each demonstration's ``source`` (``session``, ``annotation``, ``span``, ``frame0``) locates it
    in its session's truth.
    """
    from lfo.core.angles import wrap_quarter

    root = Path(root)
    truths = {p.parent.relative_to(root).as_posix(): json.loads(p.read_text(encoding="utf-8"))
              for p in sorted(root.rglob("truth.json"))}
    expected = {(k, a["id"]) for k, t in truths.items() for a in t["annotations"]}
    pos, yaw, role, wrong, found = [], [], [], [], set()
    for d in demos:
        key, ann_id = d.source["session"], d.source["annotation"]
        truth = truths[key]
        ann = next(a for a in truth["annotations"] if a["id"] == ann_id)
        found.add((key, ann_id))
        if (d.action != truth["action"] or d.moving != ann["moving"]
                or list(d.source["span"]) != [ann["start"], ann["end"]]):
            wrong.append(f"{key}:{ann_id}")
        poses = np.asarray(truth["poses"])
        f0, n = int(d.source["frame0"]), len(d.frames)
        for i, name in enumerate(d.names):
            seen = runs_to_mask(truth["seen"][name], truth["length"])[f0: f0 + n]
            pos.append(np.hypot(*(d.frames[:, i, :2] - poses[f0: f0 + n, i, :2]).T)[seen])
            yaw.append(np.abs(wrap_quarter(d.frames[:, i, 2] - poses[f0: f0 + n, i, 2]))[seen])
            role.append(np.full(int(seen.sum()), i == d.moving))
    missing = sorted(f"{k}:{a}" for k, a in expected - found)
    cat = lambda xs, dtype=float: np.concatenate(xs) if xs else np.zeros(0, dtype)  # noqa: E731
    return RoundTrip(cat(pos), cat(yaw), cat(role, bool), wrong, missing)
