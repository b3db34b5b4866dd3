"""The command contract's small parts: one-line errors, JSON output, where the configs are.

Composing a command's config and running it is :mod:`lfo.pipeline.commands`.
"""

from __future__ import annotations

import sys
from pathlib import Path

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
