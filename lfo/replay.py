"""``python -m lfo.replay path=SESSION annotation=ID out=clip.mp4 [topdown=true]``.

Replays one captured demonstration kinematically (the blocks at their captured poses, frame by
frame) in the 3-D scene fitted to its session: the table at its fitted extent, the camera where
the Kinect stood (:mod:`lfo.sim3d.fit`). The caption is the annotation's sentence; with
``topdown=true`` a top-down view of the table-plane poses stands beside the camera view.
"""

from __future__ import annotations

from pathlib import Path

from lfo.pipeline.commands import run_command
from lfo.utils.errors import InputError


def replay(path, annotation: str, out, topdown: bool = False, margin: int = 15, width: int = 640,
           height: int = 480, progress: bool = True) -> int:
    """Render the replay clip; return its frame count (see the module docstring).

    Raises:
        InputError: no single session at ``path``, an unknown annotation, a table that cannot be fitted.
    """
    from lfo.capture.demos import load_captures
    from lfo.capture.ecat import find_sessions
    from lfo.sim3d.fit import fit_scene, states_of
    from lfo.sim3d.render import Renderer, render_states, write_clip

    path = Path(path).expanduser().resolve()
    sessions = find_sessions(path)
    if len(sessions) != 1:
        raise InputError(f"expected one session, found {len(sessions)}: give one session folder or files.param", path)
    result = load_captures(sessions[0], margin=int(margin))
    if not result.sessions:
        notes = "; ".join(n for r in result.reports for n in r.notes) or "no usable block poses"
        raise InputError(f"cannot replay: {notes}", sessions[0])
    demos = {str((d.source or {}).get("annotation")): d for d in result.demos}
    if str(annotation) not in demos:
        raise InputError(f"no annotation {annotation!r}; the session has {', '.join(demos) or 'none'}", sessions[0])
    demo = demos[str(annotation)]
    scene = fit_scene(result.sessions[0].frame, demo.block_size)
    states = states_of(scene, demo.frames)
    if progress:
        from tqdm import tqdm

        states = tqdm(states, desc="replay", unit="frame")
    with Renderer(scene, width, height) as renderer:
        return write_clip(out, render_states(renderer, states, demo.sentence, moving=demo.moving, beside=topdown),
                          fps=demo.fps)


def main(cfg) -> int:
    out = Path(str(cfg.out)).expanduser().resolve()
    if out.suffix.lower() != ".mp4":
        raise InputError("out: expected an .mp4 file", out)
    n = replay(cfg.path, str(cfg.annotation), out, bool(cfg.topdown), int(cfg.margin), int(cfg.width), int(cfg.height))
    print(f"wrote {out} ({n} frames)")
    return 0


if __name__ == "__main__":
    raise SystemExit(run_command("replay", main))
