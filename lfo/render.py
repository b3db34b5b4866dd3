"""``python -m lfo.render task=around n=30 out=clips/ [agent=...] [artifacts=DIR]``: clips for raters.

Each layout is performed by the agent (planned in the 2-D simulator with the progress function
as reward, as ``lfo.perform`` does), the plan is executed step by step in MuJoCo physics
(``sim=3d``: the hand slides the cube; each step's ``to`` is the pose physics reached), and the
result is rendered from the capture's point of view (the Kinect's) as an H.264 MP4, 640 x 480
at 30 fps, with the sentence as a caption and a top-down inset. ``out/manifest.json``
(``lfo.clips/1``) lists every clip with its action, sentence, layout, agent, model version,
final progress, automatic evaluator score and trajectory, for the review app. The manifest is
rewritten (atomically) after every clip, so an interrupted batch still lists what it finished.
"""

from __future__ import annotations

import contextlib
import re
import time
from pathlib import Path

import numpy as np

from lfo.utils.cli import run_command
from lfo.utils.errors import InputError

MANIFEST_FORMAT = "lfo.clips/1"


def clip_id(action: str, index: int, agent: str) -> str:
    """``<action>-<NNN>-<agent>`` with only ``[A-Za-z0-9._-]``."""
    return re.sub(r"[^A-Za-z0-9._-]", "-", f"{action}-{index:03d}-{agent}")


def final_progress(model, demo) -> float | None:
    """The progress function's value at the end of the demonstration, where it can be scored."""
    try:
        return float(np.asarray(model.score_poses(demo.poses()[None], demo.moving))[0, -1])
    except Exception:  # a model without score_poses: leave the field empty rather than guess
        return None


def render_batch(action: str, out: Path, demos: list, model, model_version: str, view: str = "3d",
                 inset: bool = True, sim: str = "3d", width: int = 640, height: int = 480,
                 progress_bar: bool = True, captions: bool = True) -> dict:
    """Execute (``sim=3d``) and render each planned demonstration; write clips + manifest.

    ``captions=False`` leaves the sentence off the frames: clips for the review app's
    "which sentence" experiment must not show the answer.

    Returns:
        The manifest object (also written to ``out/manifest.json``).
    """
    from tqdm import tqdm

    from lfo.core.actions import sentence_for
    from lfo.evaluate.rules import evaluate
    from lfo.sim3d import fit  # noqa: F401  (MUJOCO_GL chosen before MuJoCo loads)
    from lfo.sim3d.physics import execute_demonstration
    from lfo.sim3d.render import Renderer, caption, render_states, topdown, write_clip
    from lfo.sim3d.scene import Scene
    from lfo.utils import atomic

    if view not in ("3d", "topdown"):
        raise InputError(f"view={view!r}: expected 3d or topdown")
    if sim not in ("3d", "2d"):
        raise InputError(f"sim={sim!r}: expected 3d (execute in physics) or 2d (as planned)")
    out.mkdir(parents=True, exist_ok=True)
    manifest = {"format": MANIFEST_FORMAT, "clips": []}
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
            cid = clip_id(action, i, demo.planner or "agent")
            text = sentence if captions else None
            if view == "3d":
                frames = render_states(renderer, states, text, inset=inset, moving=demo.moving)
            else:
                frames = (_topdown_frame(p, shown, text, width, height, topdown, caption) for p in shown.poses())
            n = write_clip(out / f"{cid}.mp4", frames, fps=shown.fps)
            manifest["clips"].append({
                "id": cid, "file": f"{cid}.mp4", "action": action, "sentence": sentence, "layout": i,
                "agent": demo.planner, "model_version": model_version, "view": view, "frames": int(n),
                "progress": final_progress(model, shown), "evaluator": float(evaluate(shown, action)),
                "trajectory": shown.to_json(),
            })
            atomic.write_json(out / "manifest.json", manifest, indent=None)
    if not demos:
        atomic.write_json(out / "manifest.json", manifest, indent=None)
    return manifest


def _topdown_frame(poses, demo, text, width, height, topdown, caption):
    img = np.full((height, width, 3), 40, np.uint8)
    view = topdown(poses, demo.table, demo.block_size, demo.moving, size=height)
    x0 = (width - height) // 2
    img[:, x0:x0 + height] = view
    return caption(img, text)


def main(cfg) -> int:
    from lfo.core.actions import parse_action
    from lfo.perform import agent_choice, layouts_for, load_progress, perform_layouts

    action = parse_action(cfg.task.action)
    out = Path(str(cfg.out)).expanduser().resolve()
    if out.exists() and not out.is_dir():
        raise InputError("out: expected a folder for the clips", out)
    artifacts = Path(str(cfg.artifacts or f"artifacts/{cfg.task.name}")).expanduser().resolve()
    agent_name, params = agent_choice(cfg)
    for key in ("width", "height"):
        if int(cfg[key]) < 16 or int(cfg[key]) % 2:
            raise InputError(f"{key}={cfg[key]}: expected an even number of pixels >= 16")
    if str(cfg.view) not in ("3d", "topdown") or str(cfg.sim) not in ("3d", "2d"):
        raise InputError(f"view={cfg.view} sim={cfg.sim}: expected view 3d|topdown and sim 3d|2d")
    model = load_progress(action, artifacts, str(cfg.reward))
    version = str(getattr(model, "version", None) or "rules")
    table, layouts = layouts_for(cfg, model)
    from lfo.sim3d import gl  # noqa: F401  (a bad MUJOCO_GL fails here, before planning)

    t0 = time.perf_counter()
    demos = perform_layouts(action, agent_name, params, layouts, table, model, int(cfg.seed),
                            float(cfg.time_budget) if cfg.time_budget else None,
                            float(cfg.speed) if cfg.speed else None, artifacts / "policies")
    t1 = time.perf_counter()
    manifest = render_batch(action, out, demos, model, version, str(cfg.view), bool(cfg.inset), str(cfg.sim),
                            int(cfg.width), int(cfg.height), captions=bool(cfg.get("caption", True)))
    t2 = time.perf_counter()
    frames = sum(c["frames"] for c in manifest["clips"])
    print(f"{len(manifest['clips'])} clips ({frames} frames) of {action!r} by {agent_name} -> {out} "
          f"(planning {t1 - t0:.1f} s, physics + rendering {t2 - t1:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(run_command("render", main))
