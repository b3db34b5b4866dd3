"""Durability: SIGKILL the real server in the middle of a load run, restart, lose nothing."""

from __future__ import annotations

import pytest

from lfo.review.loadtest import durability_run


@pytest.mark.slow
def test_sigkill_mid_load_loses_no_acknowledged_answer(tmp_path):
    res = durability_run(tmp_path, raters=6, answers=15, kill_after=30)
    assert res["acknowledged_before_kill"] >= 30
    assert res["acknowledged_before_kill"] < res["expected_rows"]  # it really died mid-run
    assert res["rows_after_restart"] >= res["acknowledged_before_kill"]
    assert res["lost_after_restart"] == 0
    assert res["integrity_after_restart"] == "ok"
    assert res["resubmitted_new_rows"] == 0  # idempotent across the restart
    assert res["final_rows"] == res["expected_rows"] and res["final_duplicated"] == 0 and res["final_lost"] == 0
    assert res["final_integrity"] == "ok"  # and the run completed: exactly raters x answers rows
