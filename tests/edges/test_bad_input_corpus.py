"""Hostile inputs through the real commands (issue 23): each is refused cheaply under the contract.

Every case runs ``python -m lfo.<command> ...`` as a user would (cwd a fresh folder) and must end
with exit status 2, exactly one stderr line ``error: ...`` (``note:`` lines aside), no traceback,
nothing written (the folder listed before and after), in under 5 s and 300 MB peak RSS, measured
on the child itself (``os.wait4``). The limits are docs/limits.md. ``pytest -s`` prints the table.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import pytest

from tests.helpers.ecat_fixture import write_markers, write_session

MAX_SECONDS = 5.0
MAX_RSS_MB = 300.0

TRAJ = {"format": "lfo.trajectory/1", "action": "around", "start": [[0.1, -0.2, 0.3], [-0.25, 0.05, 1.1]],
        "steps": [{"object": 0, "to": [0.05, 0.22, 0.4], "ok": True}]}
LAYOUTS = {"format": "lfo.configs/1", "block_size": 0.15, "table": [-0.76, -0.76, 0.76, 0.76],
           "configs": [{"blocks": [[0.3, 0.3, 0.0], [-0.3, -0.3, 0.0]], "moving": 0}]}


def _json(d: Path, name: str, obj) -> str:
    (d / name).write_text(json.dumps(obj))
    return name


def traj(d: Path, **change) -> str:
    return _json(d, "t.json", [{**TRAJ, **change}])


def layouts(d: Path, config: dict | None = None, **change) -> str:
    obj = {**LAYOUTS, **change}
    if config is not None:
        obj["configs"] = [{**LAYOUTS["configs"][0], **config}]
    return _json(d, "layouts.json", obj)


def deep(d: Path) -> str:
    (d / "deep.json").write_text("[" * 100_000)
    return "deep.json"


def read_only(d: Path) -> Path:
    """A folder this process cannot create files in (root ignores permission bits: /sys refuses it)."""
    if os.geteuid() == 0:
        return Path("/sys")
    ro = d / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    return ro


def session(d: Path, edit: Callable[[str], str] = lambda s: s) -> str:
    write_markers(d / "data" / "markers.json")
    path = write_session(d / "data" / "SlideToward" / "Session1")
    path.write_text(edit(path.read_text(encoding="utf-8-sig")), encoding="utf-8")
    return "data"


def far_frame(text: str) -> str:
    """One block marker record moved to frame 30,000,000."""
    i = text.index('<marker frame="', text.index("<markers3d"))
    j = text.index('"', i + len('<marker frame="'))
    return text[:i] + '<marker frame="30000000' + text[j:]


def huge_table(text: str) -> str:
    """The table polygon's first corner at 1e308 m."""
    i = text.index("<marker frame", text.index('name="table"'))
    k = text.index(">", i) + 1
    return text[:k] + "1e308" + text[text.index(",", k):]


def model_folder(d: Path, weights: bytes | None) -> str:
    """artifacts/around/progress with a model.json and ``weights`` as model.pt (None: NaN tensors)."""
    folder = d / "artifacts" / "around" / "progress"
    folder.mkdir(parents=True)
    (folder / "model.json").write_text(json.dumps({"format": "lfo.progress/1", "action": "around"}))
    if weights is None:
        _torch(f"torch.save({{'net.weight': torch.full((2, 2), float('nan'))}}, {str(folder / 'model.pt')!r})")
    else:
        (folder / "model.pt").write_bytes(weights)
    return "artifacts/around"


def _torch(code: str) -> None:
    """Run ``code`` with torch in a child: torch in the test process would inflate every child's RSS."""
    subprocess.run([sys.executable, "-c", f"import torch; {code}"], check=True)


def truncated_policy(d: Path) -> str:
    (d / "artifacts" / "around" / "policies").mkdir(parents=True)
    path = d / "artifacts" / "around" / "policies" / "reinforce_continuous.pt"
    _torch(f"torch.save({{'policy': {{'w': torch.zeros(64, 64)}}, 'value': {{'w': torch.zeros(64)}}}}, {str(path)!r})")
    path.write_bytes(path.read_bytes()[:300])
    return "artifacts/around"


def read_only_location(d: Path) -> Path:
    return Path("/sys") if os.geteuid() == 0 else d / "ro"


@dataclass
class Case:
    name: str
    args: Callable[[Path], list]  # the command and its overrides, given the case's folder (inputs written there)
    watch: Callable[[Path], Path] | None = None  # an output location outside the folder, listed too


P = ["lfo.perform", "task=around", "reward=rules", "agent=greedy_continuous", "out=o"]

CASES = [
    # 1. tiny files asking for huge work
    Case("score fps=1e7", lambda d: ["lfo.score", "task=around", f"trajectories={traj(d, fps=1e7)}"]),
    Case("classify fps=1e7", lambda d: ["lfo.classify", f"trajectories={traj(d, fps=1e7)}"]),
    Case("qsr fps=1e7", lambda d: ["lfo.qsr", f"trajectories={traj(d, fps=1e7)}"]),
    Case("qsr speed=1e-9", lambda d: ["lfo.qsr", f"trajectories={traj(d, speed=1e-9)}"]),
    Case("qsr 999 steps at 0.01 m/s", lambda d: ["lfo.qsr", f"trajectories={traj(d, steps=[{'to': [0.5 * (i % 2), 0, 0]} for i in range(999)], speed=0.01)}"]),
    Case("capture frame=30000000", lambda d: ["lfo.capture", f"path={session(d, far_frame)}", "out=demos.json"]),
    Case("perform n=1e9", lambda d: [*P, "n=1000000000"]),
    Case("perform 20k layouts", lambda d: [*P, f"configs={_json(d, 'many.json', {**LAYOUTS, 'configs': LAYOUTS['configs'] * 20001})}"]),
    Case("perform speed=1e-9", lambda d: [*P, "speed=1e-9"]),
    # 2. tracebacks before
    Case("qsr out= under a file", lambda d: ["lfo.qsr", f"trajectories={traj(d)}", f"out={d / 't.json' / 'x.json'}"]),
    Case("qsr out= a folder", lambda d: ["lfo.qsr", f"trajectories={traj(d)}", f"out={d}"]),
    Case("qsr out= read-only folder", lambda d: ["lfo.qsr", f"trajectories={traj(d)}", f"out={read_only(d) / 'x.json'}"],
         watch=read_only_location),
    Case("score out= a folder", lambda d: ["lfo.score", "task=around", f"trajectories={traj(d)}", f"out={d}"]),
    Case("perform out= a file", lambda d: [*P[:-1], f"out={traj(d)}"]),
    Case("qsr [ x 100000", lambda d: ["lfo.qsr", f"trajectories={deep(d)}"]),
    Case('perform "moving": "one"', lambda d: [*P, f"configs={layouts(d, {'moving': 'one'})}"]),
    Case('perform "block_size": "big"', lambda d: [*P, f"configs={layouts(d, block_size='big')}"]),
    Case('qsr "moving": "one"', lambda d: ["lfo.qsr", f"trajectories={traj(d, moving='one')}"]),
    Case('qsr "block_size": "big"', lambda d: ["lfo.qsr", f"trajectories={traj(d, block_size='big')}"]),
    Case("perform n=abc", lambda d: [*P, "n=abc"]),
    Case("perform speed=fast", lambda d: [*P, "speed=fast"]),
    Case("render n=abc", lambda d: ["lfo.render", "task=around", "n=abc", "out=clips"]),
    Case("synth n=abc", lambda d: ["lfo.synth", "n=abc", "out=synth"]),
    Case("score 0-byte model.pt", lambda d: ["lfo.score", "task=around", f"trajectories={traj(d)}", f"artifacts={model_folder(d, b'')}"]),
    Case("score NaN model.pt", lambda d: ["lfo.score", "task=around", f"trajectories={traj(d)}", f"artifacts={model_folder(d, None)}"]),
    Case("perform truncated policy", lambda d: [*P[:3], "agent=reinforce_continuous", "out=o", f"artifacts={truncated_policy(d)}", "n=1"]),
    Case("perform untrained policy", lambda d: [*P[:3], "agent=actor_critic_discrete", "out=o", "artifacts=nothing", "n=1"]),
    Case("capture table at 1e308", lambda d: ["lfo.capture", f"path={session(d, huge_table)}", "out=demos.json"]),
    Case("qsr table 1e308", lambda d: ["lfo.qsr", f"trajectories={traj(d, table=[-1e308, -1, 1e308, 1])}"]),
    # 3. nonsense accepted before
    Case("perform overlapping blocks", lambda d: [*P, f"configs={layouts(d, {'blocks': [[0, 0, 0], [0.05, 0, 0]]})}"]),
    Case("perform block 5 m off the table", lambda d: [*P, f"configs={layouts(d, {'blocks': [[5.3, 0, 0], [-0.3, 0, 0]]})}"]),
    Case("perform block_size 100", lambda d: [*P, f"configs={layouts(d, block_size=100)}"]),
    Case("perform block_size 0", lambda d: [*P, f"configs={layouts(d, block_size=0)}"]),
    Case("render overlapping blocks", lambda d: ["lfo.render", "task=around", "reward=rules", "out=clips",
                                                 f"configs={layouts(d, {'blocks': [[0, 0, 0], [0.05, 0, 0]]})}"]),
    # 4. adding keys
    Case("qsr +key=", lambda d: ["lfo.qsr", "+foo=1", f"trajectories={traj(d)}"]),
    Case("qsr ++key=", lambda d: ["lfo.qsr", "++foo=1", f"trajectories={traj(d)}"]),
    Case("score ++key=", lambda d: ["lfo.score", "task=around", "++foo=1", f"trajectories={traj(d)}"]),
    Case("train ++key=", lambda d: ["lfo.train", "task=around", "++foo=1"]),
    # 5. partial output: outputs are checked before the work
    Case("capture plot= read-only", lambda d: ["lfo.capture", f"path={session(d)}", "out=demos.json", f"plot={read_only(d) / 'plots'}"],
         watch=read_only_location),
    Case("capture out= a folder", lambda d: ["lfo.capture", f"path={session(d)}", "out=data"]),
    Case("synth out= under a file", lambda d: ["lfo.synth", f"out={traj(d)}/sub"]),
    Case("replay out= under a file", lambda d: ["lfo.replay", f"path={session(d)}/SlideToward/Session1", "annotation=a1",
                                                f"out={traj(d)}/x.mp4"]),
    Case("events out= a folder", lambda d: ["lfo.events", "path=.", f"out={d}"]),
]


def _garbage_db(d: Path) -> str:
    (d / "garbage.sqlite").write_bytes(os.urandom(4096))
    return "garbage.sqlite"


#: lfo.review's cases: the same contract, and no database file made for bad arguments.
REVIEW_CASES = [
    Case("review port=abc", lambda d: ["lfo.review", "port=abc", "db=r.sqlite"]),
    Case("review port=70000", lambda d: ["lfo.review", "port=70000", "db=r.sqlite"]),
    Case("review db=garbage", lambda d: ["lfo.review", f"db={_garbage_db(d)}"]),
    Case("review db=new clips=missing", lambda d: ["lfo.review", "db=new.sqlite", "clips=no/such/folder"]),
]


def listing(root: Path) -> set[tuple[str, int]]:
    """Every path under ``root`` (hidden ones too) with its size, for 'nothing written'."""
    if not root.is_dir():
        return set()
    if root == Path("/sys"):
        return {(p.name, 0) for p in root.iterdir()}
    return {(str(p.relative_to(root)), p.stat().st_size if p.is_file() else -1) for p in root.rglob("*")}


#: Runs the command as its own child and writes [exit status, wall seconds, peak RSS KiB] measured
#: on it with os.wait4. The launcher is a bare Python: Linux starts a child's ru_maxrss from the
#: process it was forked from, so forking the command from pytest (numpy, maybe torch) would
#: count pytest's memory as the command's.
LAUNCHER = """
import json, os, subprocess, sys, time
t0 = time.perf_counter()
proc = subprocess.Popen(sys.argv[2:])
_, status, usage = os.wait4(proc.pid, 0)
seconds = time.perf_counter() - t0
proc.returncode = os.waitstatus_to_exitcode(status)
open(sys.argv[1], "w").write(json.dumps([proc.returncode, seconds, usage.ru_maxrss]))
"""


@dataclass
class Result:
    code: int
    stderr: str
    seconds: float
    rss_mb: float
    written: set
    args: list


def run_case(case: Case, base: Path) -> Result:
    d = base / f"{re.sub(r'[^A-Za-z0-9.-]+', '_', case.name)}-{abs(hash(case.name)) % 10**6}"
    d.mkdir(parents=True)
    args = [str(a) for a in case.args(d)]
    watched = [d] + ([case.watch(d)] if case.watch else [])
    before = [listing(w) for w in watched]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err, tempfile.NamedTemporaryFile() as cost:
        launcher = subprocess.Popen([sys.executable, "-c", LAUNCHER, cost.name, sys.executable, "-m", *args],
                                    cwd=d, stdout=out, stderr=err, env=env)
        launcher.wait(timeout=120)
        code, seconds, rss_kib = json.loads(Path(cost.name).read_text())
        err.seek(0)
        stderr = err.read().decode("utf-8", "replace")
    written = set().union(*(listing(w) - b for w, b in zip(watched, before)))
    return Result(code, stderr, seconds, rss_kib / 1024, written, args)


#: What each case's one line must say (a regex): the right refusal, not merely some error.
EXPECT = {
    "score fps=1e7": r"fps: 1\d+\.0 is outside", "classify fps=1e7": r"fps: 1\d+\.0 is outside",
    "qsr fps=1e7": r"fps: 1\d+\.0 is outside", "qsr speed=1e-9": r"speed: 1e-09 is outside",
    "qsr 999 steps at 0.01 m/s": r"make over \d+ frames", "capture frame=30000000": r"frame 30000000 is outside",
    "perform n=1e9": r"n=1000000000", "perform 20k layouts": r"20001 layouts", "perform speed=1e-9": r"speed: 1e-09",
    "qsr out= under a file": r"is a file", "qsr out= a folder": r"is a folder", "qsr out= read-only folder": r"cannot write",
    "score out= a folder": r"is a folder", "perform out= a file": r"is a file", "qsr [ x 100000": r"nested too deeply",
    'perform "moving": "one"': r"moving: expected an integer, got 'one'",
    'perform "block_size": "big"': r"block_size: expected a number, got 'big'",
    'qsr "moving": "one"': r"moving: expected an integer, got 'one'",
    'qsr "block_size": "big"': r"block_size: expected a number, got 'big'",
    "perform n=abc": r"n=abc", "perform speed=fast": r"speed=fast", "render n=abc": r"n=abc", "synth n=abc": r"n=abc",
    "score 0-byte model.pt": r"model\.pt: unreadable weights", "score NaN model.pt": r"NaN",
    "perform truncated policy": r"reinforce_continuous\.pt: unreadable weights",
    "perform untrained policy": r"no trained policy for agent 'actor_critic_discrete' at .*actor_critic_discrete\.pt; train it first", "capture table at 1e308": r"beyond 100 m",
    "qsr table 1e308": r"table: -1e\+308 is outside", "perform overlapping blocks": r"the blocks overlap",
    "perform block 5 m off the table": r"off the table", "perform block_size 100": r"block_size: 100 is outside",
    "perform block_size 0": r"block_size: 0 is outside", "render overlapping blocks": r"the blocks overlap",
    "qsr +key=": r"adding or deleting keys", "qsr ++key=": r"adding or deleting keys",
    "score ++key=": r"adding or deleting keys", "train ++key=": r"adding or deleting keys",
    "capture plot= read-only": r"plot=.*cannot write", "capture out= a folder": r"is a folder",
    "synth out= under a file": r"is a file", "replay out= under a file": r"is a file", "events out= a folder": r"is a folder",
    "review port=abc": r"port=abc", "review port=70000": r"port=70000: not a TCP port",
    "review db=garbage": r"garbage\.sqlite: .*not a database", "review db=new clips=missing": r"no/such/folder",
}


def test_every_case_says_what_it_refuses():
    assert {c.name for c in CASES + REVIEW_CASES} == set(EXPECT)


def check(case: Case, r: Result) -> None:
    lines = [line for line in r.stderr.replace("\r", "\n").splitlines() if line.strip() and not line.startswith("note:")]
    where = f"{case.name}: {' '.join(r.args)}\n{r.stderr}"
    assert r.code == 2, where
    assert len(lines) == 1 and lines[0].startswith("error: ") and len(lines[0]) > len("error: "), where
    assert "Traceback" not in r.stderr, where
    assert re.search(EXPECT[case.name], lines[0]), f"{where}\nexpected: {EXPECT[case.name]}"
    assert not r.written, f"{where}\nwritten: {sorted(r.written)}"
    assert r.seconds < MAX_SECONDS, f"{where}\n{r.seconds:.2f} s"
    assert r.rss_mb < MAX_RSS_MB, f"{where}\n{r.rss_mb:.0f} MB"


def heavy(case: Case) -> bool:
    """Cases whose command imports torch (the agents' schemas, a model): run alone, so two
    torch imports on two cores do not slow each other past the time bound."""
    return case.name.split()[0] in ("perform", "render") or "model.pt" in case.name


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> dict[str, Result]:
    """Every case run once, two at a time (the machine's two cores), with the cost table printed."""
    base = tmp_path_factory.mktemp("corpus")
    light = [c for c in CASES if not heavy(c)]
    with ThreadPoolExecutor(max_workers=2) as pool:
        done = dict(zip([c.name for c in light], pool.map(lambda c: run_case(c, base), light)))
    done.update((c.name, run_case(c, base)) for c in CASES if heavy(c))
    done = {c.name: done[c.name] for c in CASES}
    print(f"\n{'case':36} {'exit':>4} {'s':>6} {'MB':>6}  stderr")
    for name, r in done.items():
        print(f"{name:36} {r.code:4d} {r.seconds:6.2f} {r.rss_mb:6.0f}  {r.stderr.strip().splitlines()[-1][:110] if r.stderr.strip() else ''}")
    print(f"max {max(r.seconds for r in done.values()):.2f} s, {max(r.rss_mb for r in done.values()):.0f} MB")
    return done


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_command_refuses_bad_input_cheaply(case, results):
    check(case, results[case.name])


@pytest.mark.parametrize("case", REVIEW_CASES, ids=[c.name for c in REVIEW_CASES])
def test_review_command_bad_inputs(case, tmp_path):
    check(case, run_case(case, tmp_path))


def test_sigterm_during_render_leaves_no_temporary_file(tmp_path):
    """SIGTERM while a clip is being encoded: exit 143, one line, no hidden temporary .mp4 left."""
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    out = tmp_path / "clips"
    proc = subprocess.Popen([sys.executable, "-m", "lfo.render", "task=around", "n=3", f"out={out}", "reward=rules",
                             "view=topdown", "sim=2d", "agent=greedy_continuous", "time_budget=1"],
                            cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (out.is_dir() and any(p.name.startswith(".") for p in out.iterdir())):
        time.sleep(0.02)
    assert proc.poll() is None, proc.stderr.read()
    time.sleep(0.2)
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 143, stderr
    assert stderr.replace("\r", "\n").strip().splitlines()[-1] == "error: terminated"
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]
