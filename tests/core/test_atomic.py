import math
import os

import pytest

from lfo.utils import atomic
from lfo.utils.errors import InputError


def test_failed_write_leaves_nothing(tmp_path):
    target = tmp_path / "out.json"
    with pytest.raises(ValueError):
        atomic.write_json(target, {"x": math.nan})
    assert not target.exists() and list(tmp_path.iterdir()) == []


def test_existing_file_survives_a_failed_write(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic.atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("boom")
    assert target.read_text() == "old" and len(list(tmp_path.iterdir())) == 1


def test_write_json_writes_one_space_indented_json_with_a_final_newline(tmp_path):
    target = tmp_path / "out.json"
    atomic.write_json(target, {"a": [1, 2]})
    assert target.read_text() == '{\n "a": [\n  1,\n  2\n ]\n}\n'
    atomic.write_json(target, {"a": 1}, indent=None)
    assert target.read_text() == '{"a": 1}\n'


def test_write_text_and_bytes_arrive_exactly(tmp_path):
    atomic.write_text(tmp_path / "t.txt", "grade: 10 — ok\n")
    assert (tmp_path / "t.txt").read_bytes() == "grade: 10 — ok\n".encode("utf-8")
    atomic.write_bytes(tmp_path / "b.bin", b"\x00\xff")
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\xff"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.bin", "t.txt"]


def test_atomic_path_keeps_the_suffix_and_writes_beside_the_target(tmp_path):
    with atomic.atomic_path(tmp_path / "sub" / "clip.mp4") as tmp:
        assert tmp.parent == tmp_path / "sub" and tmp.suffix == ".mp4" and tmp.name.startswith(".clip.")
        tmp.write_bytes(b"x")
    with atomic.atomic_path(tmp_path / "plot.png", suffix=".svg") as tmp:
        assert tmp.suffix == ".svg"
        tmp.write_bytes(b"y")
    assert (tmp_path / "sub" / "clip.mp4").read_bytes() == b"x" and (tmp_path / "plot.png").read_bytes() == b"y"


def test_check_writable_accepts_a_new_file_and_returns_it_resolved(tmp_path):
    assert atomic.check_writable(tmp_path / "a" / ".." / "new.json") == tmp_path / "new.json"
    assert atomic.check_writable(tmp_path / "deep" / "er" / "new.json") == tmp_path / "deep" / "er" / "new.json"
    assert list(tmp_path.iterdir()) == []  # nothing created, the probe removed


def test_check_writable_accepts_existing_file_and_folder(tmp_path):
    (tmp_path / "old.json").write_text("{}")
    assert atomic.check_writable(tmp_path / "old.json") == tmp_path / "old.json"
    assert atomic.check_writable(tmp_path, key="plot", folder=True) == tmp_path
    assert atomic.check_writable(tmp_path / "new", folder=True) == tmp_path / "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.json"]


def test_check_writable_refuses_a_folder_for_a_file_and_a_file_for_a_folder(tmp_path):
    (tmp_path / "f.txt").write_text("x")
    with pytest.raises(InputError, match=r"^out=.*: is a folder, expected a file$"):
        atomic.check_writable(tmp_path)
    with pytest.raises(InputError, match=r"^plot=.*f\.txt: is a file, expected a folder$"):
        atomic.check_writable(tmp_path / "f.txt", key="plot", folder=True)
    with pytest.raises(InputError, match=r"^out=.*: .*f\.txt is a file, not a folder$"):
        atomic.check_writable(tmp_path / "f.txt" / "under" / "x.json")


def test_check_writable_refuses_a_folder_it_cannot_write_in(tmp_path):
    """Permission bits do not stop root, so as root the folder is sysfs, which refuses new files to anyone."""
    if os.geteuid() == 0:
        locked = "/sys"
    else:
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
    with pytest.raises(InputError, match=r"^out=.*: cannot write in /.*\(Permission denied\)$"):
        atomic.check_writable(f"{locked}/x.json")


def test_check_writable_probes_the_folder_of_an_existing_file(tmp_path):
    """An existing file in a folder that takes no new files is refused (the probe goes beside it)."""
    if os.geteuid() == 0:
        existing = "/sys/kernel/address_bits"
    else:
        folder = tmp_path / "locked"
        folder.mkdir()
        (folder / "old.json").write_text("{}")
        folder.chmod(0o500)
        existing = folder / "old.json"
    with pytest.raises(InputError, match=r"^out=.*: cannot write in /"):
        atomic.check_writable(existing)
