"""Run a ``python -m lfo.<command> key=value ...`` entry point under the command contract.

Configs live in ``tasks/`` (Hydra) and are checked against the schemas of
:mod:`lfo.pipeline.config` when they are composed: a bad override (an unknown key, a wrong type,
an unknown option), a missing required value, a missing file or malformed input becomes one line
on stderr and exit status 2. Small commands compose with Hydra's compose API (no run folders, no
log files). Overrides of earlier releases (``model.hidden=``, ``task=events``) still work: they
are rewritten to today's keys (:func:`upgrade_overrides`), with a note.
"""

from __future__ import annotations

import signal
import sys
from pathlib import Path
from typing import Callable, Sequence

from omegaconf import DictConfig, OmegaConf

from lfo.core.actions import parse_action
from lfo.models.config import FLAT_KEYS, ModelConfig
from lfo.pipeline.model_file import is_model_file, model_file_overrides
from lfo.utils.cli import CONFIG_DIR, fail
from lfo.utils.errors import InputError

#: Commands whose config has a ``task`` group.
TASK_COMMANDS = ("train", "perform", "render", "score", "classify", "feedback", "tune")
#: Commands whose config has a ``model`` group (``model=lstm``, or ``model=FILE.yaml``: :mod:`.model_file`).
MODEL_COMMANDS = ("train", "tune")

#: Each command's output settings: key -> True for a folder, False for a file. They are checked
#: writable (:func:`lfo.utils.atomic.check_writable`) before the command starts its work.
OUTPUTS: dict[str, dict[str, bool]] = {
    "qsr": {"out": False}, "score": {"out": False}, "classify": {"out": False}, "events": {"out": False},
    "capture": {"out": False, "plot": True}, "replay": {"out": False}, "synth": {"out": True},
    "perform": {"out": True}, "render": {"out": True}, "feedback": {"out": True},
    "review": {"db": False, "codes": False}, "tune": {"out": True},
}


def _split(arg: str) -> tuple[str, str, str] | None:
    """(prefix such as ``+`` or ``~``, key, value) of a ``key=value`` override, or None."""
    if "=" not in arg or arg.startswith("-"):
        return None
    key, value = arg.split("=", 1)
    prefix = key[: len(key) - len(key.lstrip("+~"))]
    return prefix, key[len(prefix):], value


def upgrade_overrides(config_name: str, argv: Sequence[str]) -> tuple[list[str], list[str]]:
    """Overrides of earlier releases rewritten to today's keys; returns (argv, notes).

    - ``task=<alias>`` (toward, next, ...) becomes the canonical action (an unknown one is an
      InputError listing the actions);
    - ``lfo.train task=events`` is ``pipeline=events``, and its ``task.<key>`` are ``events.<key>``;
    - the flat model keys (``model.hidden``, ``model.classifier_pool``) gain their section
      (``model.network.hidden``, ``model.classifier.pool``); ``model.layers`` sets both networks;
    - ``model=FILE.yaml`` (``lfo.train``, ``lfo.tune``) is the ``model.<section>.<key>=...``
      overrides the file holds (:mod:`lfo.pipeline.model_file`; a bad file is an InputError naming it).
    """
    out, notes = [], []
    parts = [_split(a) for a in argv]
    for arg in argv:
        if arg[:1] in ("+", "~") and not arg.lstrip("+~").startswith("hydra"):
            raise InputError(f"{arg}: adding or deleting keys is not allowed; the settings are fixed by the schema "
                             f"(python -m lfo.{config_name} --help lists them)")
    events = config_name == "train" and any(p and p[1] == "task" and p[2] == "events" for p in parts)
    for arg, p in zip(argv, parts):
        if p is None:
            out.append(arg)
            continue
        prefix, key, value = p
        if key == "model" and config_name in MODEL_COMMANDS and is_model_file(value):
            expanded = model_file_overrides(value, prefix)
            out += expanded
            notes.append(f"model={value} is " + (" ".join(expanded) if expanded else "no setting (an empty file)"))
        elif key == "task" and config_name in TASK_COMMANDS:
            if events:
                out.append("pipeline=events")
                notes.append("task=events is pipeline=events")
                continue
            if "," not in value:  # a sweep's list stays for Hydra (each option file is there)
                value = parse_action(value)
            out.append(f"{prefix}task={value}")
        elif events and key.startswith("task."):
            out.append(f"{prefix}events.{key[len('task.'):]}={value}")
            notes.append(f"{key} is events.{key[len('task.'):]}")
        elif config_name in MODEL_COMMANDS and key.startswith("model.") and key.count(".") == 1:
            flat = key[len("model."):]
            if flat == "layers":
                out += [f"{prefix}model.network.layers={value}", f"{prefix}model.classifier.layers={value}"]
                notes.append("model.layers is model.network.layers and model.classifier.layers")
            elif flat in FLAT_KEYS:
                section = FLAT_KEYS[flat]
                name = flat.removeprefix("classifier_") if section == "classifier" else flat
                out.append(f"{prefix}model.{section}.{name}={value}")
                notes.append(f"{key} is model.{section}.{name}")
            else:
                out.append(arg)
        else:
            out.append(arg)
    return out, notes


def compose_config(config_name: str, overrides: Sequence[str]) -> DictConfig:
    """Compose ``tasks/<config_name>.yaml`` with ``overrides`` against its schema; raise InputError
    if they are bad or a required value is missing."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    from lfo.pipeline.schemas import register

    register(config_name, overrides)
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
            cfg = compose(config_name=config_name, overrides=list(overrides))
    except (HydraException, OmegaConfBaseException) as exc:
        raise InputError(f"bad override: {explain(exc)}") from exc
    finally:
        GlobalHydra.instance().clear()
    missing = sorted(k for k in OmegaConf.missing_keys(cfg) if not k.startswith("hydra"))
    if missing:
        raise InputError(f"{missing[0]}=... is required (python -m lfo.{config_name} --help lists the settings)")
    return cfg


def explain(exc: BaseException) -> str:
    """One line from Hydra's and OmegaConf's chained errors: what was asked and why it was refused."""
    lines: list[str] = []
    seen = 0
    while exc is not None and seen < 4:
        text = str(exc).strip()
        first = text.splitlines()[0] if text else ""
        if "$VALUE" in first or not first:
            break
        if "Available options" in text:  # an unknown group option: list the options, not the schemas
            listed = text.split("Available options", 1)[1].split("Config search path", 1)[0]
            options = [o.strip() for o in listed.splitlines()[1:] if o.startswith("\t")
                       and not o.strip().endswith("_schema")]
            first = first.replace("In 'train': ", "") + f" (options: {', '.join(options)})"
        if first.startswith("To append"):
            break
        lines.append(first.rstrip("."))
        exc, seen = exc.__cause__, seen + 1
    return ": ".join(lines) or type(exc).__name__


def run_command(config_name: str, fn: Callable[[DictConfig], int | None], argv: Sequence[str] | None = None) -> int:
    """Compose the config from ``argv`` (default ``sys.argv[1:]``) and run ``fn(cfg)``.

    ``InputError`` (and a missing/unreadable file) become a one-line error and exit 2; the outputs
    (:data:`OUTPUTS`) are checked writable before ``fn`` starts. An ``OSError`` that escapes ``fn``
    (a file it could not read or write) is the last line of defence: one line naming the file,
    exit 2, never a traceback. SIGTERM is raised as an exception (exit 143) so that the atomic
    writers' cleanups run and no hidden temporary file is left behind.
    Returns ``fn``'s return value (0 if it returns None) for ``raise SystemExit(...)``.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if any(a in ("-h", "--help") for a in argv):
        print_help(config_name, [a for a in argv if "=" in a])
        return 0
    previous = _terminate_as_exception()
    try:
        argv, notes = upgrade_overrides(config_name, argv)
        for note in notes:
            print(f"note: {note}", file=sys.stderr)
        cfg = compose_config(config_name, argv)
        check_outputs(config_name, cfg)
        result = fn(cfg)
    except InputError as exc:
        fail(str(exc))
    except FileNotFoundError as exc:
        fail(f"{exc.filename}: no such file")
    except OSError as exc:  # PermissionError, IsADirectoryError, NotADirectoryError, a full disk, ...
        fail(f"{exc.filename or 'input/output'}: {exc.strerror or exc}")
    except RecursionError:
        fail("input nested too deeply")
    except Terminated:
        fail("terminated", code=143)
    except KeyboardInterrupt:
        fail("interrupted", code=130)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    return int(result or 0)


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so ``finally`` and ``except BaseException`` cleanups run."""


def _terminate_as_exception():
    """Install a SIGTERM handler that raises :class:`Terminated`; return the previous handler
    (None where handlers cannot be installed: not the main thread)."""
    def handler(signum, frame):
        raise Terminated(signum)

    try:
        return signal.signal(signal.SIGTERM, handler)
    except ValueError:
        return None


def check_outputs(config_name: str, cfg) -> None:
    """Check every output setting of the command (:data:`OUTPUTS`) writable, before any work."""
    from lfo.utils.atomic import check_writable

    for key, folder in OUTPUTS.get(config_name, {}).items():
        value = cfg.get(key)
        if value not in (None, "", "-"):
            check_writable(str(value), key, folder=folder)


def run_task_command(config_name: str, main) -> int:
    """:func:`run_command` for a command with ``task=`` (its aliases are upgraded there too)."""
    return run_command(config_name, main)


def print_help(config_name: str, overrides: Sequence[str]) -> None:
    """The usage line and the composed defaults (with ``overrides`` applied where they compose)."""
    try:
        cfg = compose_config(config_name, upgrade_overrides(config_name, overrides)[0])
        shown = OmegaConf.to_yaml(cfg)
    except InputError:  # a mandatory choice (task: ???) not given: show the raw file
        shown = (CONFIG_DIR / f"{config_name}.yaml").read_text(encoding="utf-8")
    main_spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    command = main_spec.name.removesuffix(".__main__") if main_spec else f"lfo.{config_name}"
    print(f"usage: python -m {command} key=value ...\n\ndefaults:\n{shown}")


def task_action(cfg) -> str | None:
    """The canonical action of the composed ``task`` group, or None when none was chosen."""
    task = cfg.get("task") if hasattr(cfg, "get") else None
    if task is None:
        return None
    return parse_action(task.get("action") or task.get("name"))


def user_path(value) -> Path:
    """A path the user typed, relative to their working directory."""
    return Path(str(value)).expanduser().resolve()


def model_settings(overrides: Sequence[str] = ()) -> ModelConfig:
    """The model settings ``lfo.train`` would use (``tasks/model/lstm.yaml`` with ``overrides`` such as
    ``model.network.hidden=32``), for scripts that train outside the command."""
    cfg = compose_config("train", ["task=around", *upgrade_overrides("train", overrides)[0]])
    return OmegaConf.to_object(cfg.model)


def agent_option(name: str) -> dict:
    """The params of the agent option ``name`` (``tasks/agent/<name>.yaml`` over its class's defaults)."""
    cfg = compose_config("perform", ["task=around", "out=-", f"agent={name}"])
    return OmegaConf.to_container(cfg.agent.params, resolve=True)
