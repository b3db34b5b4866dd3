"""The QSR thresholds and primitives' own checks: what is accepted at the edges, and each refusal's words."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.features import qsr
from lfo.features.qsr import QSRParams
from lfo.utils.errors import InputError


def refused(message: str, **kw) -> None:
    with pytest.raises(InputError) as err:
        QSRParams(**kw)
    assert err.value.message == message


def test_thresholds_accepted_at_their_edges():
    p = QSRParams(argd={"touching": 0.5, "close": 1.5}, mos=0.0, qtc=0.0, touch=0.0,
                  orient={"aligned": 0.5, "rest": 45})
    assert p.argd_values == (0.5, 1.5) and p.orient_values == (0.5, 45.0) and p.mos == 0.0
    assert QSRParams(argd={"far": "2"}).argd == {"far": 2.0}  # numbers given as text, as Hydra may pass them


def test_bad_thresholds_are_refused_with_the_reason():
    refused("argd: expected a mapping label -> threshold in block sizes, got {}", argd={})
    refused("argd: expected a mapping label -> threshold in block sizes, got [1.5]", argd=[1.5])
    refused("argd.close: expected a positive threshold in block sizes, got 0", argd={"close": 0})
    refused("argd.close: expected a positive threshold in block sizes, got -1", argd={"close": -1})
    refused("argd.close: expected a number, got 'near'", argd={"close": "near"})
    refused("argd.close: expected a finite number, got inf", argd={"close": math.inf})
    refused("argd: thresholds must be distinct, got {'a': 1.0, 'b': 1.0}", argd={"a": 1, "b": 1})
    refused("orient: expected a mapping label -> degrees (0-45], got {}", orient={})
    refused("orient: expected a mapping label -> degrees (0-45], got 'x'", orient="x")
    refused("orient.a: expected a number, got None", orient={"a": None, "b": 45})
    for bounds in ({"a": 0, "b": 45}, {"a": 20, "b": 40}, {"a": 45, "b": 45.0}):
        with pytest.raises(InputError, match=r"^orient: distinct bounds in \(0, 45\] degrees, the last 45"):
            QSRParams(orient=bounds)
    refused("mos: expected a threshold >= 0 in metres per frame, got -0.1", mos=-0.1)
    refused("qtc: expected a number, got 'x'", qtc="x")
    refused("touch: expected a finite number, got nan", touch=math.nan)


def test_argd_index_thresholds():
    assert qsr.argd_index([0.5, 1.0, 1.5, 9.0], [1.0]).tolist() == [0, 0, 0, 0]  # one threshold: one bin
    assert qsr.argd_index([1.0, 1.0000001, 2.0, 3.0], [1.0, 2.0]).tolist() == [0, 1, 1, 1]
    for bad in ([], [2.0, 1.0], [1.0, 1.0], [[1.0, 2.0]]):
        with pytest.raises(InputError) as err:
            qsr.argd_index([1.0], bad)
        assert err.value.message == f"argd thresholds: expected distinct ascending numbers, got {list(bad)}"


def test_orient_index_with_bounds_short_of_45_degrees_stays_in_range():
    """Beyond the last bound the last label (as argd does); the primitive does not rely on QSRParams."""
    assert qsr.orient_index(np.radians([5, 15, 30, 44]), 0.0, [10.0, 20.0]).tolist() == [0, 1, 1, 1]


def test_cardir_equal_within_the_given_tolerance():
    assert qsr.cardir([0.0, 0.05], [0.0, 0.0], eq_tol=0.1).item() == "eq"
    assert qsr.cardir([0.0, 0.5], [0.0, 0.0], eq_tol=0.5).item() == "eq"  # exactly at the tolerance
    assert qsr.cardir([0.0, 0.5], [0.0, 0.0]).item() == "n"


def test_moving_code_over_a_batch_of_takes():
    xy = np.zeros((3, 4, 2))
    xy[1, 2:, 0] = 0.01  # take 1 moves at frame 2
    xy[2, :, 1] = np.arange(4) * 0.01  # take 2 moves every frame
    assert qsr.moving_code(xy, 0.005).tolist() == [[-1, 0, 0, 0], [-1, 0, 1, 0], [-1, 1, 1, 1]]


def test_relations_use_the_given_orient_bounds_and_touch():
    params = QSRParams(orient={"square": 5, "off": 45}, touch=0.05)
    turned = np.array([[[0.0, 0.0, math.radians(10)], [0.5, 0.0, 0.0]]])
    assert qsr.relations(turned, 0, block_size=0.125, params=params)["orient"] == ["off"]  # 10 is beyond 5
    assert qsr.relations(turned, 0, block_size=0.125)["orient"] == ["aligned"]
    gap = np.array([[[0.0, 0.0, 0.0], [0.135, 0.0, 0.0]]])  # 1 cm apart: within 0.1 sizes, not within 0.05
    assert qsr.relations(gap, 0, block_size=0.125, params=params)["rcc"] == ["dc"]
    assert qsr.relations(gap, 0, block_size=0.125)["rcc"] == ["ec"]
