"""The guard's figures and the CV script's knot are checked before any training: a misspelt figure
would measure nothing, and a guard holding nothing would let the whole update through."""

from __future__ import annotations

import importlib.util

import pytest

from lfo.pipeline.grades_feedback import GUARDED, HELD_OUT_KEYS, checked_figures


def test_known_figures_pass_and_unknown_or_none_are_refused():
    assert checked_figures(GUARDED) == GUARDED
    assert checked_figures(iter(["final_ge_0.8_fraction_rule_1"])) == ("final_ge_0.8_fraction_rule_1",)
    assert set(GUARDED) <= set(HELD_OUT_KEYS)
    with pytest.raises(ValueError, match="auc_othr"):
        checked_figures(["auc_other", "auc_othr"])
    with pytest.raises(ValueError, match="none"):
        checked_figures([])


def _cv():
    spec = importlib.util.spec_from_file_location("grades_cv", "scripts/grades_cv.py")
    cv = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cv)
    return cv


@pytest.mark.parametrize("flags, says", [(["--success", "7"], "GRADE,PROGRESS"),
                                         (["--success", "7,1.5"], "inside 0..1"),
                                         (["--success", "12,0.8"], "inside 0..10"),
                                         (["--guard-figures", "auc_other,auc_othr"], "auc_othr"),
                                         (["--guard-watch", "1"], "K >= 2")])
def test_the_cv_script_refuses_a_bad_knot_or_figure_before_reading_anything(tmp_path, capsys, flags, says):
    with pytest.raises(SystemExit) as stop:
        _cv().main(["--artifacts", str(tmp_path / "none"), "--ratings", str(tmp_path / "none.json"),
                   "--out", str(tmp_path / "cv"), *flags])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert says in err and "Traceback" not in err
    assert not (tmp_path / "cv").exists()


def test_the_cv_script_finds_each_actions_model_in_either_layout(tmp_path):
    """Per task (``artifacts/<action>/progress``, lfo.train's) and one models-stage folder holding every
    action (generalisation.py's ``seed0/``: the task's model in ``progress/``, the rest in ``others/``)."""
    import json

    cv = _cv()
    per_task = tmp_path / "artifacts"
    (per_task / "past" / "progress").mkdir(parents=True)
    assert cv.model_folders(per_task, "past") == (per_task / "past" / "progress", per_task / "past")
    stage = tmp_path / "seed0"
    (stage / "progress").mkdir(parents=True)
    (stage / "others" / "past" / "progress").mkdir(parents=True)
    (stage / "metrics.json").write_text(json.dumps({"action": "around", "split": {"test_demos": []}}))
    assert cv.model_folders(stage, "around") == (stage / "progress", stage)
    assert cv.model_folders(stage, "past") == (stage / "others" / "past" / "progress", stage)
