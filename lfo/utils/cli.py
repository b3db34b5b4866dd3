"""Run a ``python -m lfo.<command> key=value ...`` entry point under the command contract.

Configs live in ``tasks/`` (Hydra). Small commands compose their config with Hydra's
compose API (no run folders, no log files); a bad override, a missing file or malformed
input becomes one line on stderr and exit status 2.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Callable, Sequence

from omegaconf import DictConfig, OmegaConf

from lfo.utils.errors import InputError

#: The Hydra config folder: ``tasks/`` at the repository root (shipped beside the package).
CONFIG_DIR = Path(__file__).resolve().parents[2] / "tasks"


def fail(message: str, code: int = 2) -> None:
    """Print one line ``error: ...`` to stderr and exit with ``code``."""
    first = str(message).strip().splitlines()[0] if str(message).strip() else "error"
    print(f"error: {first}", file=sys.stderr)
    raise SystemExit(code)


def emit_json(obj, out=None) -> None:
    """Write ``obj`` as JSON to ``out`` (atomically, relative to the user's cwd) or print it."""
    import json

    from lfo.utils.atomic import write_json

    if out:
        write_json(Path(str(out)).expanduser().resolve(), obj, indent=None)
    else:
        sys.stdout.write(json.dumps(obj, allow_nan=False) + "\n")


def compose_config(config_name: str, overrides: Sequence[str]) -> DictConfig:
    """Compose ``tasks/<config_name>.yaml`` with ``overrides``; raise InputError if they are bad."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
            cfg = compose(config_name=config_name, overrides=list(overrides))
    except (HydraException, OmegaConfBaseException) as exc:
        raise InputError(f"bad overrides {list(overrides)}: {str(exc).splitlines()[0]}") from exc
    finally:
        GlobalHydra.instance().clear()
    return cfg


def run_command(config_name: str, fn: Callable[[DictConfig], int | None], argv: Sequence[str] | None = None) -> int:
    """Compose the config from ``argv`` (default ``sys.argv[1:]``) and run ``fn(cfg)``.

    ``InputError`` (and a missing/unreadable file) become a one-line error and exit 2.
    Returns ``fn``'s return value (0 if it returns None) for ``raise SystemExit(...)``.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if any(a in ("-h", "--help") for a in argv):
        try:
            cfg = compose_config(config_name, [a for a in argv if "=" in a])
        except InputError:  # a mandatory choice (task: ???) not given: show the raw file
            cfg = OmegaConf.load(CONFIG_DIR / f"{config_name}.yaml")
        main_spec = getattr(sys.modules.get("__main__"), "__spec__", None)
        command = main_spec.name.removesuffix(".__main__") if main_spec else f"lfo.{config_name}"
        print(f"usage: python -m {command} key=value ...\n\ndefaults:\n{OmegaConf.to_yaml(cfg)}")
        return 0
    try:
        cfg = compose_config(config_name, argv)
        result = fn(cfg)
    except InputError as exc:
        fail(str(exc))
    except FileNotFoundError as exc:
        fail(f"{exc.filename}: no such file")
    except KeyboardInterrupt:
        fail("interrupted", code=130)
    return int(result or 0)
