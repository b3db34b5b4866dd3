"""Rendering as a library call: planned demonstrations executed in physics and rendered as clips.

Each demonstration is executed step by step in MuJoCo physics (``sim=3d``: the hand slides the
cube; each step's ``to`` is the pose physics reached) and rendered from the capture's point of
view (the Kinect's) as an H.264 MP4, or seen from above (``view=topdown``). ``manifest.json``
(``lfo.clips/1``, :mod:`lfo.core.clips`) is rewritten (atomically) after every clip, so an
interrupted batch still lists what it finished.
"""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np

from lfo.core.clips import Clip, clip_id, write_manifest
from lfo.utils.errors import InputError


def final_progress(model, demo) -> float | None:
    """The progress function's value at the end of the demonstration, where it can be scored."""
    try:
        return float(np.asarray(model.score_poses(demo.poses()[None], demo.moving))[0, -1])
    except Exception:  # a model without score_poses: leave the field empty rather than guess
        return None


def render_batch(action: str, out: Path, demos: list, model, model_version: str, view: str = "3d",
                 inset: bool = True, sim: str = "3d", width: int = 640, height: int = 480,
                 progress_bar: bool = True, captions: bool = True, first: int = 0) -> list[Clip]:
    """Execute (``sim=3d``) and render each planned demonstration; write clips + manifest.

    ``captions=False`` leaves the sentence off the frames: clips for the review app's
    "which sentence" experiment must not show the answer. ``first``: the layout index of the
    first demonstration (a part of a batch split across Ray workers: ids and layouts stay the batch's).

    Returns:
        The clips, as listed in ``out/manifest.json`` (:mod:`lfo.core.clips`).
    """
    from tqdm import tqdm

    from lfo.core.actions import sentence_for
    from lfo.evaluate.rules import evaluate
    from lfo.sim3d import fit  # noqa: F401  (MUJOCO_GL chosen before MuJoCo loads)
    from lfo.sim3d.physics import execute_demonstration
    from lfo.sim3d.render import Renderer, caption, render_states, topdown, write_clip
    from lfo.sim3d.scene import Scene

    if view not in ("3d", "topdown"):
        raise InputError(f"view={view!r}: expected 3d or topdown")
    if sim not in ("3d", "2d"):
        raise InputError(f"sim={sim!r}: expected 3d (execute in physics) or 2d (as planned)")
    out.mkdir(parents=True, exist_ok=True)
    clips: list[Clip] = []
    sentence = sentence_for(action)
    scene = Scene.build(table=demos[0].table, block_size=demos[0].block_size) if demos else None
    with (Renderer(scene, width, height) if view == "3d" else contextlib.nullcontext()) as renderer:
        for i, demo in enumerate(tqdm(demos, desc=f"render {action}", unit="clip", disable=not progress_bar)):
            states: list[np.ndarray] = []
            if sim == "3d":
                shown = execute_demonstration(demo, scene, record_states=states)
            else:
                shown = demo
                from lfo.sim3d.fit import states_of

                scene.reset()
                states = states_of(scene, demo.poses())
            shown.sentence = sentence
            cid = clip_id(action, f"{first + i:03d}", demo.planner or "agent")
            text = sentence if captions else None
            if view == "3d":
                frames = render_states(renderer, states, text, inset=inset, moving=demo.moving)
            else:
                frames = (_topdown_frame(p, shown, text, width, height, topdown, caption) for p in shown.poses())
            n = write_clip(out / f"{cid}.mp4", frames, fps=shown.fps)
            clips.append(Clip(
                id=cid, folder=str(out), file=f"{cid}.mp4", action=action, sentence=sentence, layout=first + i,
                agent=demo.planner, model_version=model_version, view=view, frames=int(n),
                progress=final_progress(model, shown), evaluator=float(evaluate(shown, action)),
                trajectory=shown.to_json()))
            write_manifest(out, clips)
    if not demos:
        write_manifest(out, clips)
    return clips


def _topdown_frame(poses, demo, text, width, height, topdown, caption):
    img = np.full((height, width, 3), 40, np.uint8)
    view = topdown(poses, demo.table, demo.block_size, demo.moving, size=height)
    x0 = (width - height) // 2
    img[:, x0:x0 + height] = view
    return caption(img, text)
