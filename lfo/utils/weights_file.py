"""A torch weights file checked without torch: the zip archive, its pickle, every float finite.

Why: refusing a 0-byte, truncated, hostile or NaN-weight ``model.pt`` or policy file should not
cost a torch import (a quarter of a gigabyte, seconds) before the command has said what is
wrong (docs/limits.md). ``torch.save`` writes a zip archive: ``<name>/data.pkl`` (a pickle of
the state dict whose tensors refer to storages by key) and ``<name>/data/<key>`` (each
storage's raw bytes, little-endian). The pickle is read with an unpickler that builds only
plain containers and stand-ins for tensors: any other class is refused, as
``torch.load(weights_only=True)`` refuses it. The real load (``weights_only=True``) still
follows; this only says no early, and tests compare it with torch's own verdict.
"""

from __future__ import annotations

import collections
import os
import pickle
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfo.utils.errors import InputError

#: Storage classes the unpickler accepts, with their element type (None: no NaN possible).
STORAGES = {"FloatStorage": np.float32, "DoubleStorage": np.float64, "HalfStorage": np.float16,
            "BFloat16Storage": "bfloat16", "LongStorage": None, "IntStorage": None, "ShortStorage": None,
            "CharStorage": None, "ByteStorage": None, "BoolStorage": None}
#: The most raw tensor bytes a weights file may hold (the models here are well under 10 MB).
MAX_BYTES = 512 * 2**20


@dataclass(frozen=True)
class _StorageType:
    name: str


@dataclass(frozen=True)
class _Storage:
    kind: str
    key: str


@dataclass(frozen=True)
class Tensor:
    """A tensor's place in the file: its storage and shape (no data is loaded)."""

    storage: _Storage
    shape: tuple


def _rebuild_tensor_v2(storage, offset, size, stride, *rest):
    return Tensor(storage, tuple(size))


def _rebuild_parameter(data, requires_grad, hooks, *rest):
    return data


_ALLOWED = {("torch._utils", "_rebuild_tensor_v2"): _rebuild_tensor_v2,
            ("torch._utils", "_rebuild_parameter"): _rebuild_parameter,
            ("collections", "OrderedDict"): collections.OrderedDict}


class _Unpickler(pickle.Unpickler):
    def find_class(self, module, name):
        if module == "torch" and name in STORAGES:
            return _StorageType(name)
        if (module, name) in _ALLOWED:
            return _ALLOWED[(module, name)]
        raise pickle.UnpicklingError(f"{module}.{name} is not allowed in a weights file")

    def persistent_load(self, pid):
        if not (isinstance(pid, tuple) and len(pid) >= 3 and pid[0] == "storage" and isinstance(pid[1], _StorageType)):
            raise pickle.UnpicklingError("unknown persistent reference")
        return _Storage(pid[1].name, str(pid[2]))


def read_weights(path: str | os.PathLike) -> dict:
    """The state dict of a torch zip file with :class:`Tensor` stand-ins (InputError naming the file)."""
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as z:
            pkl = [n for n in z.namelist() if n.endswith("/data.pkl")]
            if len(pkl) != 1:
                raise InputError("unreadable weights: not a torch archive (no data.pkl)", path)
            return _Unpickler(z.open(pkl[0])).load()
    except zipfile.BadZipFile as exc:
        raise InputError(f"unreadable weights: {exc} (truncated, empty or not a torch file)", path) from None
    except (pickle.UnpicklingError, EOFError, ValueError, TypeError, AttributeError, IndexError) as exc:
        raise InputError(f"unreadable weights: {exc}", path) from None
    except OSError as exc:
        raise InputError(f"cannot read weights: {exc.strerror or exc}", path) from None


def check_weights_file(path: str | os.PathLike) -> None:
    """Refuse a weights file that is not a (nested) mapping of tensors or holds NaN/inf, without torch."""
    path = Path(path)
    state = read_weights(path)
    tensors: list[tuple[str, Tensor]] = []

    def walk(obj, where):
        if isinstance(obj, Tensor):
            tensors.append((where, obj))
        elif isinstance(obj, dict):
            for k, v in obj.items():
                walk(v, f"{where}.{k}" if where else str(k))
        else:
            raise InputError(f"weights: {where or 'the file'} is not a tensor or a mapping of tensors", path)

    if not isinstance(state, dict) or not state:
        raise InputError("weights: expected a non-empty mapping of names to tensors", path)
    walk(state, "")
    total = 0
    with zipfile.ZipFile(path) as z:
        prefix = next(n for n in z.namelist() if n.endswith("/data.pkl"))[: -len("data.pkl")]
        seen = set()
        for where, t in tensors:
            key = t.storage.key
            if key in seen:
                continue
            seen.add(key)
            try:
                info = z.getinfo(f"{prefix}data/{key}")
            except KeyError:
                raise InputError(f"weights: {where}: its data is missing from the archive", path) from None
            total += info.file_size
            if total > MAX_BYTES:
                raise InputError(f"weights: over {MAX_BYTES // 2**20} MiB of tensors (docs/limits.md)", path)
            kind = STORAGES[t.storage.kind]
            if kind is None:
                continue
            raw = z.read(info)
            if kind == "bfloat16":  # the top half of a float32
                values = (np.frombuffer(raw[: len(raw) // 2 * 2], "<u2").astype(np.uint32) << 16).view(np.float32)
            else:
                values = np.frombuffer(raw[: len(raw) // np.dtype(kind).itemsize * np.dtype(kind).itemsize],
                                       np.dtype(kind).newbyteorder("<"))
            if not np.all(np.isfinite(values)):
                raise InputError(f"weights: {where!r} contains NaN or infinite values", path)
