"""How a Ray sweep starts: an address where nothing listens is refused at once, and the
command's imports go on in a thread while Ray starts (:func:`lfo.pipeline.cluster.session.import_while`)."""

from __future__ import annotations

import socket
import subprocess
import sys
import textwrap

import pytest

from lfo.pipeline.cluster.session import import_while


def _module(tmp_path, name: str, body: str) -> str:
    (tmp_path / f"{name}.py").write_text(textwrap.dedent(body))
    return name


def test_import_while_imports_in_a_thread_and_returns_what_wait_returns(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(tmp_path))
    slow = _module(tmp_path, "lfo_test_slow_import", """
        import threading, time
        time.sleep(0.2)
        IMPORTED_IN = threading.current_thread().name
    """)
    assert import_while(lambda: "joined", [slow]) == "joined"
    mod = sys.modules[slow]
    assert mod.IMPORTED_IN == "lfo-imports"  # not the caller's thread
    monkeypatch.delitem(sys.modules, slow)


def test_a_failing_import_is_left_to_the_caller_and_waits_errors_pass_through(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(tmp_path))
    broken = _module(tmp_path, "lfo_test_broken_import", "raise ImportError('broken on purpose')\n")
    after = _module(tmp_path, "lfo_test_after_broken", "X = 1\n")
    assert import_while(lambda: 7, [broken, after]) == 7  # the thread's failure is not raised here
    assert broken not in sys.modules and after not in sys.modules  # it stopped at the first failure
    with pytest.raises(ImportError, match="broken on purpose"):
        __import__(broken)  # the caller's own import fails where it would have
    with pytest.raises(ValueError, match="no cluster"):
        import_while(lambda: (_ for _ in ()).throw(ValueError("no cluster")), [after])
    assert after in sys.modules  # the thread was joined before the error went on
    monkeypatch.delitem(sys.modules, after)


def test_a_sweep_to_an_address_where_nothing_listens_is_refused_with_one_line(tmp_path):
    with socket.socket() as s:  # a port that was free a moment ago: nothing listens there
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    r = subprocess.run([sys.executable, "-m", "lfo.train", "-m", "task=closer", "hydra/launcher=ray",
                        f"ray.address=127.0.0.1:{port}"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr[-2000:]
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"error: ray.address=127.0.0.1:{port}: no Ray cluster answers"), lines
    assert not (tmp_path / "artifacts").exists()
