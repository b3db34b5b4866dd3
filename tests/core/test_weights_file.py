"""The torch-free weights check against torch's own reading of the same files."""

from __future__ import annotations

import subprocess
import sys

import pytest

from lfo.utils.errors import InputError
from lfo.utils.weights_file import check_weights_file, read_weights

MAKE = """
import math, sys, collections, torch
path, kind = sys.argv[1], sys.argv[2]
net = torch.nn.LSTM(3, 4)
sd = collections.OrderedDict(net.state_dict())
if kind == "nan": sd["weight_ih_l0"][1, 2] = math.nan
if kind == "inf_half": sd = {"w": torch.tensor([1.0, math.inf]).half()}
if kind == "bf16": sd = {"w": torch.tensor([1.0, -2.5]).bfloat16(), "n": torch.arange(4)}
if kind == "bf16_nan": sd = {"w": torch.tensor([1.0, math.nan]).bfloat16()}
if kind == "nested": sd = {"policy": dict(net.state_dict()), "value": {"b": torch.zeros(2, dtype=torch.float64)}}
if kind == "param": sd = {"p": torch.nn.Parameter(torch.ones(3))}
class Payload:
    pass
if kind == "object": sd = {"w": torch.zeros(2), "x": Payload()}
torch.save(sd, path)
try:
    torch.load(path, weights_only=True); print("torch-ok")
except Exception as e:
    print("torch-refused")
"""


def make(tmp_path, kind):
    path = tmp_path / f"{kind}.pt"
    out = subprocess.run([sys.executable, "-c", MAKE, str(path), kind], capture_output=True, text=True, check=True)
    return path, out.stdout.strip()


@pytest.mark.parametrize("kind", ["plain", "nested", "bf16", "param"])
def test_files_torch_reads_pass(tmp_path, kind):
    path, torch_says = make(tmp_path, kind)
    assert torch_says == "torch-ok"
    check_weights_file(path)
    assert read_weights(path)


@pytest.mark.parametrize("kind", ["nan", "inf_half", "bf16_nan"])
def test_non_finite_weights_are_refused(tmp_path, kind):
    path, _ = make(tmp_path, kind)
    with pytest.raises(InputError, match="NaN or infinite"):
        check_weights_file(path)


def test_what_weights_only_refuses_is_refused_too(tmp_path):
    path, torch_says = make(tmp_path, "object")
    assert torch_says == "torch-refused"
    with pytest.raises(InputError, match="not allowed"):
        check_weights_file(path)


def test_empty_truncated_and_foreign_files(tmp_path):
    path, _ = make(tmp_path, "plain")
    data = path.read_bytes()
    for name, content in (("empty.pt", b""), ("cut.pt", data[: len(data) // 2]), ("text.pt", b"hello")):
        bad = tmp_path / name
        bad.write_bytes(content)
        with pytest.raises(InputError, match="unreadable weights") as exc:
            check_weights_file(bad)
        assert str(exc.value).startswith(str(bad))
