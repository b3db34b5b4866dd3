"""``python -m lfo.train task=<action>``: the whole pipeline for one action, end to end.

capture (the embedded synthetic default set, or ``data=DIR``) -> features -> progress model +
action classifier (``stage=models``) -> agents performing on unseen layouts, evaluation, report,
plots and clips (``stage=agents``). ``pipeline=events`` trains the manner x path slot model
instead (``task=events``, its earlier spelling, still works).
Everything lands in ``artifacts/<task>/`` (``artifacts=DIR`` overrides), with the resolved config.
``-m`` sweeps (``-m task=around,past seed=0,1``) write one folder per job.
"""

from __future__ import annotations

import sys

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from lfo.pipeline.commands import compose_config, print_help, upgrade_overrides
from lfo.utils.cli import CONFIG_DIR, fail
from lfo.utils.errors import InputError


def _multirun() -> bool:
    try:
        return HydraConfig.get().mode.name == "MULTIRUN"
    except ValueError:  # not under @hydra.main
        return False


@hydra.main(config_path=str(CONFIG_DIR), config_name="train", version_base="1.3")
def _hydra_main(cfg: DictConfig) -> None:
    from lfo.pipeline.train import print_summary, train

    try:
        print_summary(train(cfg, multirun=_multirun()))
    except InputError as exc:
        fail(str(exc))


def main(argv: list[str] | None = None) -> int:
    """Upgrade and validate the overrides up front (bad ones exit 2 with one line), then hand over to Hydra."""
    from lfo.pipeline.schemas import register
    from lfo.pipeline.train import check

    argv = list(sys.argv[1:] if argv is None else argv)
    if any(a in ("-h", "--help") for a in argv):
        print_help("train", [a for a in argv if "=" in a])
        return 0
    try:
        argv, notes = upgrade_overrides("train", argv)
    except InputError as exc:
        fail(str(exc))
    for note in notes:
        print(f"note: {note}", file=sys.stderr)
    sweep = any(a in ("-m", "--multirun") for a in argv)
    plain = [a for a in argv if not a.startswith("-") and not a.startswith(("hydra.", "hydra/"))]
    if not sweep and not any(a in ("--cfg", "-c", "--info") for a in argv):
        try:
            check(compose_config("train", plain))
        except InputError as exc:
            fail(str(exc))
    if sweep and "hydra/launcher=ray" in argv:  # a cluster that does not answer is refused before any work
        from lfo.pipeline.cluster.sweep import start_ray

        try:
            start_ray(plain)
        except InputError as exc:
            fail(str(exc))
        except KeyboardInterrupt:
            print("interrupted: no job had started", file=sys.stderr)
            return 130
    register()
    sys.argv = [sys.argv[0], *argv]
    try:
        _hydra_main()
    except KeyboardInterrupt:  # a sweep's jobs were cancelled; no job folder is left half-written
        print("interrupted: the running jobs were stopped; finished jobs' folders are complete", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
