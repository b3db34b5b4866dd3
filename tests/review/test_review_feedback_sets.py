"""Grades in the review store become the feedback loop's training sets (:mod:`lfo.pipeline.feedback`)."""

from __future__ import annotations

import numpy as np

from lfo.pipeline.feedback import demonstration_from_step, feedback_sets


def test_feedback_sets_from_grades_and_wrong_step_marks(store):
    exp = store.experiment("grade")
    raters = [store.add_rater(n) for n in ("ann", "bob")]
    plan = {"around-000-v1": (9, 8), "around-001-v1": (1, 2), "around-000-v2": (5, 6), "closer-000-v1": (0, 0)}
    for r, col in zip(raters, (0, 1)):
        for clip, grades in plan.items():
            store.submit(r, exp, clip=clip, grade=grades[col], comment="because",
                         wrong_step=1 if (clip == "around-000-v2" and col == 0) else None)
    fb = feedback_sets(store, "around")
    assert fb.positive_clips == ["around-000-v1"]
    assert fb.negative_clips == ["around-001-v1"]
    assert fb.marked == [("around-000-v2", 1)]
    assert len(fb.positives) == 1 and len(fb.negatives) == 2
    assert fb.mean_grades == {"around-000-v1": 8.5, "around-001-v1": 1.5, "around-000-v2": 5.5}
    seg = next(d for d in fb.negatives if (d.source or {}).get("wrong_step") == 1)
    full = store.clip("around-000-v2")["trajectory"]
    assert np.allclose(seg.start[0], full["steps"][0]["to"]) and len(seg.steps) == len(full["steps"]) - 1
    assert seg.source["wrong_step"] == 1
    assert feedback_sets(store, "around", positive_above=9, negative_below=1).positive_clips == []


def test_demonstration_from_step_keeps_the_tail(store):
    from lfo.core.demonstration import Demonstration

    demo = Demonstration.from_json(store.clip("around-000-v1")["trajectory"])
    tail = demonstration_from_step(demo, 2)
    assert np.allclose(tail.poses()[-1], demo.poses()[-1])
    assert np.allclose(tail.poses()[0], demo.poses()[demo.step_frame_ends()[1]])
    assert demonstration_from_step(demo, 3) is None
