"""Mutation testing of the core modules with mutmut (pinned), in a scratch copy of the repository.

mutmut plants one small change at a time (a ``>`` made ``>=``, a constant nudged, an argument
dropped) in the modules that ``[tool.mutmut]`` in ``pyproject.toml`` names, and runs the fast
tests that cover each changed function. A mutant the tests do not notice *survives*. The kill
rate excludes the mutants listed as equivalent (same behaviour, with the reason) in
``scripts/mutation_equivalent.txt``; ``docs/testing.md`` reports the last run.

It runs in a scratch copy (``--work``) so the checkout never gets a ``mutants/`` folder, with
``../shared`` linked beside the copy as the tests expect it (the ``[tool.mutmut]`` settings leave
the real-data and slow tests out of the runs, for time). It is not part of CI: on this 2-core
machine a full run takes about 20 minutes.

    python scripts/mutation.py                       # every module, 2 workers
    python scripts/mutation.py --only lfo/utils/atomic.py --out artifacts/mutation

Every run starts from a fresh copy: mutmut drops its verdicts on a function whenever the tests
that cover it change, so only a whole run gives a complete count.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
import tomllib
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
EQUIVALENT = REPO / "scripts" / "mutation_equivalent.txt"
RESULT_LINE = re.compile(r"^\s+(?P<name>[\w.]+__mutmut_\d+): (?P<status>.+)$")


def pinned_version() -> str:
    """The mutmut version the ``mutation`` extra pins (kill rates are compared across runs)."""
    extras = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    (spec,) = [s for s in extras["mutation"] if s.startswith("mutmut")]
    return spec.split("==")[1]


def check_mutmut() -> None:
    want = pinned_version()
    try:
        from importlib.metadata import version

        have = version("mutmut")
    except Exception:
        have = None
    if have != want:
        sys.exit(f"error: mutmut {want} is needed (found {have}): pip install -e '.[mutation]'")


def scratch_copy(work: Path, only: list[str] | None) -> Path:
    """The tracked files (and untracked, not ignored ones) copied to ``work``, ``../shared`` linked."""
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    listed = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=REPO, check=True,
                            capture_output=True, text=True).stdout.splitlines()
    for name in listed:
        source = REPO / name
        if source.is_file():
            target = work / name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)
    shared = REPO.parent / "shared"
    if shared.is_dir():
        # tests find ../shared/data beside the tree they run from: <work>/mutants -> <work>/shared.
        os.symlink(shared, work / "shared")
    if only:
        pyproject = work / "pyproject.toml"
        text = pyproject.read_text()
        listed_modules = "".join(f'  "{m}",\n' for m in only)
        text = re.sub(r"only_mutate = \[\n(.*?)\]", f"only_mutate = [\n{listed_modules}]", text, flags=re.S)
        pyproject.write_text(text)
    return work


def list_results(work: Path, env: dict) -> dict[str, str]:
    listing = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"], cwd=work, env=env,
                             check=True, capture_output=True, text=True).stdout
    return {m["name"]: m["status"] for m in map(RESULT_LINE.match, listing.splitlines()) if m}


def read_equivalent() -> dict[str, str]:
    """``name  # reason`` lines: mutants that behave exactly like the original code."""
    listed = {}
    for line in EQUIVALENT.read_text().splitlines() if EQUIVALENT.exists() else []:
        if line.strip() and not line.startswith("#"):
            name, _, reason = line.partition("#")
            listed[name.strip()] = reason.strip()
    return listed


def module_of(mutant: str) -> str:
    """``lfo.features.qsr.x_mos__mutmut_3`` -> ``lfo/features/qsr.py``."""
    dotted = mutant.split("__mutmut_")[0].rsplit(".", 1)[0]
    # methods are named module.x«Class»«method»__mutmut_N; the module is everything before them
    return dotted.replace(".", "/") + ".py"


def summarise(results: dict[str, str], equivalent: dict[str, str]) -> dict:
    per_module: dict[str, Counter] = {}
    for name, status in results.items():
        key = "equivalent" if (status == "survived" and name in equivalent) else status
        per_module.setdefault(module_of(name), Counter())[key] += 1
    rows = {}
    for module, counts in sorted(per_module.items()):
        judged = sum(counts.values()) - counts["equivalent"] - counts["skipped"]
        caught = counts["killed"] + counts["timeout"] + counts["caught by type check"]
        rows[module] = dict(counts, judged=judged, kill_rate=round(caught / judged, 4) if judged else None)
    total = sum((Counter(c) for c in per_module.values()), Counter())
    judged = sum(total.values()) - total["equivalent"] - total["skipped"]
    caught = total["killed"] + total["timeout"] + total["caught by type check"]
    return {"modules": rows, "total": dict(total, judged=judged,
                                           kill_rate=round(caught / judged, 4) if judged else None)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--work", type=Path, default=Path("/tmp/lfo-mutation"), help="scratch copy (wiped)")
    parser.add_argument("--out", type=Path, default=REPO / "artifacts" / "mutation")
    parser.add_argument("--only", nargs="*", help="modules to mutate instead of [tool.mutmut] only_mutate")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    check_mutmut()

    env = dict(os.environ, OMP_NUM_THREADS="1", MUJOCO_GL="osmesa", PYTHONHASHSEED="0")
    work = args.work.resolve()
    scratch_copy(work, args.only)
    started = time.monotonic()
    run = subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children", str(args.workers)],
                         cwd=work, env=env)
    if run.returncode != 0:
        sys.exit(f"error: mutmut run failed with status {run.returncode} (its output is above)")
    seconds = time.monotonic() - started
    results = list_results(work, env)
    if not results:
        sys.exit("error: mutmut reported no mutants (see its output above)")
    equivalent = read_equivalent()
    summary = summarise(results, equivalent)
    summary.update(seconds=round(seconds), mutmut=pinned_version(), workers=args.workers)

    args.out.mkdir(parents=True, exist_ok=True)
    survivors = sorted(n for n, s in results.items() if s not in ("killed", "timeout") and n not in equivalent)
    with open(args.out / "survivors.md", "w") as f:
        for name in survivors:
            diff = subprocess.run([sys.executable, "-m", "mutmut", "show", name], cwd=work, env=env,
                                  capture_output=True, text=True).stdout
            f.write(f"## {name} ({results[name]})\n\n```diff\n{diff.strip()}\n```\n\n")
    stale = sorted(set(equivalent) - set(results))
    summary.update(survivors=survivors, stale_equivalent=stale)
    (args.out / "results.json").write_text(json.dumps(results, indent=1, sort_keys=True))
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1))

    print(f"{'module':36} {'mutants':>7} {'killed':>6} {'timeout':>7} {'survived':>8} {'equiv':>5} {'rate':>6}")
    for module, row in summary["modules"].items():
        rate = f"{row['kill_rate']:.1%}" if row["kill_rate"] is not None else "-"
        print(f"{module:36} {sum(v for k, v in row.items() if k not in ('judged', 'kill_rate')):7} "
              f"{row.get('killed', 0):6} {row.get('timeout', 0):7} {row.get('survived', 0):8} "
              f"{row.get('equivalent', 0):5} {rate:>6}")
    print(f"kill rate {summary['total']['kill_rate']:.1%} of {summary['total']['judged']} judged mutants, "
          f"{len(survivors)} survivors listed in {args.out / 'survivors.md'}; {seconds:.0f} s")
    if stale:
        print(f"warning: {len(stale)} equivalent entries name no mutant of this run (code moved?)")


if __name__ == "__main__":
    main()
