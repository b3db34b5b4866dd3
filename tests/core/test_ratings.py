"""The lfo.ratings/1 reader: what a good file gives, and every bad file refused with its entry named."""

from __future__ import annotations

import copy
import json

import pytest

from lfo.core.ratings import OFF_TABLE_BLOCKS, load_ratings
from lfo.utils.errors import InputError

TRAJ = {"format": "lfo.trajectory/1", "action": "next_to", "block_size": 0.15, "table": [-0.76, -0.76, 0.76, 0.76],
        "moving": 0, "start": [[-0.4, 0.0, 0.0], [0.3, 0.1, 0.5]], "steps": [{"object": 0, "to": [0.15, 0.1, 0.5], "ok": True}]}
GOOD = {"format": "lfo.ratings/1", "scale": [0, 10], "question": "How well?",
        "ratings": [{"id": "a-1", "action": "next_to", "sentence": "Slide A next to B",
                     "grades": [{"rater": "r1", "grade": 6.0}, {"rater": "r2", "grade": 8}], "trajectory": TRAJ},
                    {"id": "a-2", "action": "next", "grades": [{"rater": "r1", "grade": 0}, {"rater": "r2", "grade": 10}],
                     "trajectory": {**TRAJ, "action": None}}]}


def write(tmp_path, obj) -> str:
    path = tmp_path / "ratings.json"
    path.write_text(json.dumps(obj) if not isinstance(obj, str) else obj)
    return path


def test_a_good_file_reads_with_its_grades_and_demonstrations(tmp_path):
    r = load_ratings(write(tmp_path, GOOD))
    assert r.scale == (0.0, 10.0) and r.question == "How well?" and r.raters() == ["r1", "r2"]
    a, b = r.of("next_to")
    assert a.id == "a-1" and a.grades == (("r1", 6.0), ("r2", 8.0)) and a.mean == 7.0
    assert b.action == "next_to" and b.mean == 5.0  # an alias, and the grade limits 0 and 10 accepted
    assert a.demo.block_size == 0.15 and len(a.demo.steps) == 1


def bad(change):
    obj = copy.deepcopy(GOOD)
    change(obj)
    return obj


BAD = [
    (lambda o: o.update(format="lfo.ratings/2"), "format"),
    (lambda o: o.update(scale=[10, 0]), "scale"),
    (lambda o: o["ratings"][0]["grades"][0].update(grade=11), r"ratings\[0\]\.grades\[0\]\.grade: 11 is outside"),
    (lambda o: o["ratings"][0]["grades"][0].update(grade=-1), r"grade: -1 is outside"),
    (lambda o: o["ratings"][0]["grades"][0].update(grade=10.000001), "is outside"),
    (lambda o: o["ratings"][0]["grades"][0].update(grade="abc"), "expected a number, got 'abc'"),
    (lambda o: o["ratings"][0]["grades"][0].update(grade=float("nan")), "grade"),
    (lambda o: o["ratings"][0].update(action="jump"), "jump"),
    (lambda o: o["ratings"][1].update(id="a-1"), "'a-1' appears twice"),
    (lambda o: o["ratings"][1].update(id="../x"), r"ratings\[1\]\.id"),
    (lambda o: o["ratings"][0]["grades"].append({"rater": "r1", "grade": 3}), "grades this demonstration twice"),
    (lambda o: o["ratings"][0].update(grades=[]), "grades"),
    (lambda o: o["ratings"][0]["trajectory"]["start"][1].__setitem__(0, 0.77), r"start\[1\].*off the table"),
    (lambda o: o["ratings"][0]["trajectory"]["steps"][0].update(to=[0.76 + (OFF_TABLE_BLOCKS + 0.01) * 0.15, 0, 0]),
     r"steps\[0\]\.to.*off the table"),
    (lambda o: o["ratings"][0]["trajectory"].update(fps=1e7), "fps"),
    (lambda o: o["ratings"][0].update(action="past"), "not the rating's"),
    (lambda o: o.update(ratings=[]), "non-empty"),
]


@pytest.mark.parametrize("change, message", BAD)
def test_bad_files_are_refused_naming_the_file_and_entry(tmp_path, change, message):
    path = write(tmp_path, bad(change))
    with pytest.raises(InputError, match=message) as exc:
        load_ratings(path)
    assert str(exc.value).startswith(str(path))


def test_a_slide_may_hang_over_the_edge_up_to_the_margin(tmp_path):
    edge = 0.76 + (OFF_TABLE_BLOCKS - 0.01) * 0.15  # just inside the margin: kept (the original let cubes hang over)
    ok = bad(lambda o: o["ratings"][0]["trajectory"]["steps"][0].update(to=[edge, 0, 0]))
    assert load_ratings(write(tmp_path, ok)).ratings[0].demo.steps[0].to[0] == pytest.approx(edge)


def test_no_ratings_for_the_action_asked_is_refused(tmp_path):
    r = load_ratings(write(tmp_path, GOOD))
    with pytest.raises(InputError, match="no ratings of 'around'"):
        r.of("around")


def test_malformed_and_missing_files(tmp_path):
    with pytest.raises(InputError, match="malformed JSON"):
        load_ratings(write(tmp_path, "{"))
    with pytest.raises(InputError, match="no such file"):
        load_ratings(tmp_path / "none.json")


def test_the_released_grades_read(shared_data):
    r = load_ratings(shared_data / "human_grades" / "ratings.json")
    assert len(r.ratings) == 90 and [len(r.of(a)) for a in ("closer", "away", "next_to", "past", "around")] == [15, 15, 15, 15, 30]
    assert all(len(x.grades) == 2 for x in r.ratings) and r.raters() == ["r1", "r2"]
