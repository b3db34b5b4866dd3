"""Start ``python -m lfo.review`` in a subprocess on a free local port and wait until it serves.

Used by the browser test, the durability test, the load benchmark and the screenshot script:
they all exercise the real command, not an in-process stand-in.
"""

from __future__ import annotations

import csv
import os
import secrets
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port nobody listens on right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return s.getsockname()[1]


@dataclass
class ServerProcess:
    proc: subprocess.Popen
    url: str
    log: Path
    token: str  # the experimenter's token
    codes: dict[str, str]  # access codes of the raters invited by this start (name -> code)

    def kill(self) -> None:
        """SIGKILL: no chance to flush or clean up (what a power cut or OOM kill does to it)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=30)

    def stop(self) -> None:
        """SIGTERM, then SIGKILL after 10 s."""
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.kill()

    def __enter__(self) -> "ServerProcess":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


def start_server(db: str | os.PathLike, clips: str | os.PathLike | None = None, port: int | None = None,
                 log: str | os.PathLike | None = None, timeout: float = 90.0, extra: tuple[str, ...] = (),
                 raters: tuple[str, ...] | list[str] = (), token: str | None = None) -> ServerProcess:
    """Run ``python -m lfo.review clips=... db=... port=...`` (inviting ``raters``; the experimenter's
    token ``token`` or a random one, passed as ``LFO_REVIEW_TOKEN``); return once ``GET /`` answers 200."""
    port = port or free_port()
    db = Path(db).resolve()
    log = Path(log) if log else db.with_suffix(f".{port}.log")
    token = token or secrets.token_urlsafe(24)
    args = [sys.executable, "-m", "lfo.review", f"db={db}", f"port={port}", "host=127.0.0.1", *extra]
    if clips is not None:
        args.append(f"clips={Path(clips).resolve()}")
    codes_file = db.with_suffix(f".{port}.codes.csv")
    if raters:
        raters_file = db.with_suffix(f".{port}.raters.txt")
        raters_file.write_text("".join(f"{name}\n" for name in raters), encoding="utf-8")
        args += [f"raters={raters_file}", f"codes={codes_file}"]
    fh = open(log, "ab")
    proc = subprocess.Popen(args, stdout=fh, stderr=subprocess.STDOUT, cwd=db.parent,
                            env={**os.environ, "LFO_REVIEW_TOKEN": token})
    fh.close()
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"lfo.review exited with {proc.returncode}: {log.read_text(errors='replace')[-2000:]}")
        try:
            with urllib.request.urlopen(url + "/", timeout=2) as resp:
                if resp.status == 200:
                    codes = {}
                    if raters and codes_file.exists():
                        with open(codes_file, newline="", encoding="utf-8") as f:
                            codes = {row["name"]: row["code"] for row in csv.DictReader(f)}
                    return ServerProcess(proc, url, log, token, codes)
        except (urllib.error.URLError, ConnectionError, TimeoutError, OSError):
            time.sleep(0.1)
    proc.kill()
    raise RuntimeError(f"lfo.review did not answer on {url} within {timeout} s: {log.read_text(errors='replace')[-2000:]}")
