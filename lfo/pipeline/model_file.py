"""``model=PATH.yaml``: a file of model settings as the dotted overrides it stands for.

``model=`` names an option of the ``model`` group (``tasks/model/lstm.yaml``); a value ending in
``.yaml`` (or ``.yml``) is a file instead, such as the ``best.yaml`` that ``lfo.tune`` writes. It
is rewritten to one ``model.<section>.<key>=<value>`` override per setting it holds, in its place
on the command line, so overrides after it win, the schema checks it like any override, and it
travels wherever overrides do (``--help``, the jobs of ``-m`` sweeps). A file holds
:class:`lfo.models.config.ModelConfig`'s shape (``network: {hidden: 32}``); a ``defaults`` list
(as in the ``tasks/model/`` files) is ignored. A bad file is one :class:`InputError` naming it.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

from lfo.models.config import ModelConfig
from lfo.utils.errors import InputError

SUFFIXES = (".yaml", ".yml")
_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def is_model_file(value: str) -> bool:
    """Whether a ``model=`` value names a file (not a group option, not a sweep's list)."""
    return value.lower().endswith(SUFFIXES) and "," not in value


def model_file_overrides(value: str, prefix: str = "") -> list[str]:
    """The ``model.*`` overrides the file ``value`` holds (relative to the working directory).

    Raises:
        InputError: the file is missing or unreadable, not YAML, not a mapping, or names an
            unknown setting or a value of the wrong type (checked as Hydra would compose it).
    """
    import yaml

    path = Path(value).expanduser()
    if not path.is_file():
        raise InputError("no such file (model=FILE.yaml: a file of model settings)" if not path.exists()
                         else "is not a file", value)
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise InputError("not a text file", value) from None
    except yaml.YAMLError as exc:
        raise InputError(f"not YAML ({' '.join(str(exc).split())[:160]})", value) from None
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise InputError(f"expected a mapping of model settings (network: {{hidden: 32}}), got {type(raw).__name__}",
                         value)
    raw.pop("defaults", None)
    pairs = _leaves(raw, value)
    _check(pairs, value)
    return [f"{prefix}model.{key}={hydra_value(v, value, key)}" for key, v in pairs]


def _leaves(raw: dict, where: str) -> list[tuple[str, object]]:
    """(dotted key, value) per setting: a section's keys one level down, every other key a leaf."""
    defaults = ModelConfig()
    names = {f.name for f in dataclasses.fields(ModelConfig)}
    sections = {n for n in names if dataclasses.is_dataclass(getattr(defaults, n))}
    out = []
    for key, v in raw.items():
        if not isinstance(key, str) or key not in names:
            raise InputError(f"unknown model setting {key!r}; expected some of {sorted(names)}", where)
        if key in sections:
            if not isinstance(v, dict):
                raise InputError(f"{key}: expected a mapping of its settings, got {v!r:.60}", where)
            out += [(f"{key}.{k}", x) for k, x in v.items()]
        else:
            out.append((key, v))
    return out


def _check(pairs: list[tuple[str, object]], where: str) -> None:
    """Apply the pairs to the schema as Hydra applies overrides (struct mode, typed): refuse what it would."""
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    cfg = OmegaConf.structured(ModelConfig)
    OmegaConf.set_struct(cfg, True)
    for key, v in pairs:
        try:
            OmegaConf.update(cfg, key, v, merge=True)
        except OmegaConfBaseException as exc:
            raise InputError(f"{key}: {str(exc).splitlines()[0].rstrip('.')}", where) from None


def hydra_value(v, where: str = "", key: str = "") -> str:
    """``v`` in Hydra's override grammar, read back to the same value (else an InputError)."""
    text = _format(v, where, key)
    from hydra.core.override_parser.overrides_parser import OverridesParser

    try:
        parsed = OverridesParser.create().parse_override(f"k={text}").value()
    except Exception:  # noqa: BLE001 - any grammar failure is the file's problem
        parsed = _Unreadable
    if _plain(parsed) != _plain(v):
        raise InputError(f"{key}: the value {v!r:.60} cannot be written as an override", where)
    return text


class _Unreadable:
    """A value Hydra's parser refused."""


def _format(v, where: str, key: str) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return "'" + v.replace("'", "\\'") + "'"  # the read-back catches what this cannot quote
    if isinstance(v, (list, tuple)):
        return "[" + ",".join(_format(x, where, key) for x in v) + "]"
    if isinstance(v, dict):
        bad = [k for k in v if not isinstance(k, str) or not _KEY.match(k)]
        if bad:
            raise InputError(f"{key}: key {bad[0]!r} is not a plain name", where)
        return "{" + ",".join(f"{k}:{_format(x, where, key)}" for k, x in v.items()) + "}"
    raise InputError(f"{key}: unsupported value {v!r:.60}", where)


def _plain(v):
    """A parsed override value as plain Python, for the read-back comparison."""
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v
