"""``python -m lfo.train task=<action>``: the whole pipeline for one action, end to end.

capture (the embedded synthetic default set, or ``data=DIR``) -> features -> progress model +
action classifier (``stage=models``) -> agents performing on unseen layouts, evaluation, report,
plots and clips (``stage=agents``). ``task=events`` trains the manner x path slot model instead.
Everything lands in ``artifacts/<task>/`` (``artifacts=DIR`` overrides), with the resolved config.
``-m`` sweeps (``-m task=around,past seed=0,1``) write one folder per job.
"""

from __future__ import annotations

import sys

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from lfo.utils.cli import CONFIG_DIR, compose_config, fail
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
    """Validate single-run overrides up front (bad ones exit 2 with one line), then hand over to Hydra."""
    argv = sys.argv[1:] if argv is None else argv
    sweep = any(a in ("-m", "--multirun") for a in argv)
    plain = [a for a in argv if not a.startswith("-") and not a.startswith("hydra.")]
    if not sweep and not any(a in ("-h", "--help", "--cfg", "-c", "--info") for a in argv):
        try:
            compose_config("train", plain)
        except InputError as exc:
            fail(str(exc))
    _hydra_main()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
