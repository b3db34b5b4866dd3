"""``python -m lfo.capture path=DIR_OR_FILE out=FILE [margin=15] [plot=DIR] [hold_next_take=true]``.

Captured ECAT sessions -> demonstrations on the table plane, written as one ``lfo.trajectory/1``
list (the 15-class recordings, ``path=../shared/data/ecat_learning``, as closer / away / past
demonstrations on their support plane, one row per recording file); prints a summary table (sessions, demonstrations per action, frames, faces dropped,
frames filled, gaps rerouted, filled frames moved clear of the other cube, takes mostly filled
(mover seen in under 30 % of the span), frames held at a take's end, salience disagreements). Bad input: one line on stderr, exit 2, no output file.
"""

from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from lfo.capture.demos import CaptureResult, load_captures
from lfo.core.actions import ACTIONS
from lfo.core.demonstration import save_trajectories
from lfo.pipeline.commands import run_command
from lfo.utils.errors import InputError


def summary(result: CaptureResult) -> str:
    """The printed table: one row per session, then the totals."""
    head = ["session", "demos", *ACTIONS, "frames", "faces dropped", "faces rejected", "frames filled",
            "flicker", "gaps rerouted", "frames cleared", "mostly filled", "frames held", "salience disagree", "skipped"]
    rows = []
    per = {r.session: Counter() for r in result.reports}
    for d in result.demos:  # a recording's report is its file's (``pushto``), its session ``pushto/pushto1``
        key = d.source["session"]
        per[key if key in per else key.split("/")[0]][d.action] += 1
    for r in result.reports:
        rows.append([r.session, r.demonstrations, *(per[r.session][a] for a in ACTIONS), r.frames, r.faces_dropped,
                     r.faces_rejected, r.frames_filled, r.flicker_rejected, r.gaps_rerouted, r.frames_cleared, r.mostly_filled, r.frames_held, r.salience_disagreements, r.skipped])
    total = Counter(d.action for d in result.demos)
    unit = "recording files" if result.demos and "recording" in (result.demos[0].source or {}) else "sessions"
    rows.append([f"total ({len(result.reports)} {unit})", len(result.demos), *(total[a] for a in ACTIONS),
                 *(sum(row[i] for row in rows) for i in range(2 + len(ACTIONS), len(head)))])
    widths = [max(len(str(x)) for x in col) for col in zip(head, *rows)]
    fmt = lambda row: "  ".join(str(x).rjust(w) if i else str(x).ljust(w) for i, (x, w) in enumerate(zip(row, widths)))
    lines = [fmt(head), fmt(["-" * w for w in widths])] + [fmt(r) for r in rows]
    return "\n".join(lines)


def main(cfg: DictConfig) -> int:
    """Run the capture command (see the module docstring)."""
    from tqdm import tqdm

    for key in ("path", "out"):
        if OmegaConf.is_missing(cfg, key) or cfg[key] in (None, ""):
            raise InputError(f"{key}=... is required (python -m lfo.capture path=DIR_OR_FILE out=FILE)")
    path, out = Path(str(cfg.path)), Path(str(cfg.out))
    if not path.exists():
        raise InputError("no such file or folder", path)
    margin, smooth = _number(cfg, "margin", int), _number(cfg, "smooth", int)
    max_speed = _number(cfg, "max_speed", float)
    bar = dict(file=sys.stderr, leave=False, disable=True if cfg.quiet else None)  # None: only on a terminal
    with tqdm(desc="sessions", unit="session", **bar) as pbar:
        def progress(items):
            pbar.reset(total=len(items))
            for item in items:
                yield item
                pbar.update()

        result = load_captures(path, margin=margin, markers=cfg.markers, smooth=smooth, max_speed=max_speed,
                               progress=progress, reroute=bool(cfg.get("reroute", True)), clear=bool(cfg.get("clear", True)),
                               hold_next_take=bool(cfg.get("hold_next_take", True)))
    for r in result.reports:
        for note in r.notes:
            if "skipped" in note or "never seen" in note:
                print(f"warning: {r.session}: {note}", file=sys.stderr)
    skipped = sum(r.skipped for r in result.reports)
    if skipped:
        print(f"warning: {skipped} session(s) or annotation(s) could not be used (listed above)", file=sys.stderr)
    if not result.demos:
        raise InputError(f"no demonstrations could be cut ({result.warnings} annotation(s) skipped, see warnings)",
                         path)
    save_trajectories(out, result.demos)
    if cfg.plot:
        from lfo.capture.plot import plot_demo

        folder = Path(str(cfg.plot))
        for d in tqdm(result.demos, desc="plots", unit="plot", **bar):
            name = f"{d.source['session'].replace('/', '_')}_{d.source['annotation']}.png"
            plot_demo(d, folder / name)
    print(summary(result))
    print(f"wrote {len(result.demos)} demonstrations to {out}")
    return 0


def _number(cfg: DictConfig, key: str, kind: type):
    try:
        return kind(cfg[key])
    except (TypeError, ValueError):
        raise InputError(f"{key}={cfg[key]!r}: expected {'an integer' if kind is int else 'a number'}") from None


if __name__ == "__main__":
    raise SystemExit(run_command("capture", main))
