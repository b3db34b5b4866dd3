#!/usr/bin/env python
"""Benchmarks: ``python scripts/bench.py NAME [options]``; each prints medians and ratios as JSON.

Each benchmark lives in ``scripts/bench_<name>.py`` with ``main(argv) -> dict``.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def available() -> list[str]:
    return sorted(p.stem[len("bench_"):] for p in HERE.glob("bench_*.py"))


def main(argv: list[str]) -> int:
    if not argv or argv[0] in ("-h", "--help"):
        print(f"usage: python scripts/bench.py NAME [options]; NAME in {available()}")
        return 0 if argv else 2
    name = argv[0]
    path = HERE / f"bench_{name}.py"
    if not path.exists():
        print(f"error: unknown benchmark {name!r}; available: {', '.join(available())}", file=sys.stderr)
        return 2
    spec = importlib.util.spec_from_file_location(f"bench_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    result = module.main(argv[1:])
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
