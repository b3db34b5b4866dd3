"""The web app over real HTTP (uvicorn on a free port): pages, answers, bad input, results."""

from __future__ import annotations

import contextlib
import http.client
import logging
import re
import time

import pytest

from lfo.review import client as review_client
from lfo.review.app import COOKIE


def invite(live, name) -> str:
    """``name``'s access code (invited now; a new code if they were invited before)."""
    return live["store"].invite([name], reissue=True)[0][1]


@contextlib.contextmanager
def client(live, name=None):
    """An HTTP client with this browser's CSRF token (signed in as the invited ``name`` if given)."""
    with review_client.session(live["url"], timeout=30) as c:
        if name is not None:
            r = c.post("/api/signin", json={"name": name, "code": invite(live, name)})
            assert r.status_code == 200 and COOKIE in c.cookies
        yield c


def csrf_of(page: str) -> str:
    return re.search(r'name="csrf" value="([0-9a-f]+)"', page).group(1)


@contextlib.contextmanager
def experimenter(live):
    with review_client.experimenter(live["url"], live["token"]) as c:
        yield c


def count(live) -> int:
    return live["store"].answer_count()


def test_sign_in_with_name_and_code_sets_a_token_cookie_and_lists_experiments(live_server):
    code = invite(live_server, "Signer")
    with client(live_server) as c:
        page = c.get("/")
        assert page.status_code == 200 and 'name="name"' in page.text and 'name="code"' in page.text
        csrf = csrf_of(page.text)
        r = c.post("/signin", data={"name": "Signer", "code": code, "csrf": csrf})
        assert r.status_code == 303 and c.cookies[COOKIE]
        home = c.get("/").text
        assert "Signer" in home and "Grade" in home and "Which sentence" in home and "A/B" in home
        assert re.search(r">0 / 8<", home) and re.search(r">0 / 4<", home)
        assert c.post("/signin", data={"name": "   ", "code": code, "csrf": csrf}).status_code == 401


def test_pages_show_progress_and_hide_what_the_rater_must_not_know(live_server):
    store = live_server["store"]
    with client(live_server, "Viewer") as c:
        grade = c.get("/exp/1").text
        assert "On a scale of 0 to 10, how well does the video show the sentence?" in grade
        assert ">0 / 8<" in grade and 'id="sentence"' in grade
        which = c.get("/exp/2").text
        assert "None of these" in which and 'id="sentence"' not in which
        assert all(s in which for s in ("Slide A toward B", "Slide A away from B", "Slide A next to B",
                                        "Slide A past B", "Slide A around B"))
        ab = c.get("/exp/3").text
        assert "Which one better shows the sentence?" in ab
        for html in (grade, which, ab):  # videos by opaque queue URLs; no clip id, action or version leaks
            srcs = re.findall(r'<video[^>]*src="([^"]+)"', html)
            assert srcs and all(re.fullmatch(r"/q/\d+/\d", s) for s in srcs)
            assert not any(c["id"] in html for c in store.clips())
        video = c.get(re.findall(r'<video[^>]*src="([^"]+)"', grade)[0])
        assert video.status_code == 200 and video.headers["content-type"] == "video/mp4"
        assert video.content[4:8] == b"ftyp"
        part = c.get(re.findall(r'<video[^>]*src="([^"]+)"', grade)[0], headers={"Range": "bytes=0-99"})
        assert part.status_code == 206 and len(part.content) == 100  # seeking works


def test_form_answers_advance_the_queue(live_server):
    with client(live_server, "Former") as c:
        page = c.get("/exp/1").text
        item = re.search(r'name="item" value="(\d+)"', page).group(1)
        r = c.post("/exp/1/answer", data={"item": item, "grade": "9", "comment": "", "wrong_step": "1", "seconds": "3.5",
                                          "csrf": csrf_of(page)})
        assert r.status_code == 303
        page2 = c.get("/exp/1").text
        assert ">1 / 8<" in page2 and f'name="item" value="{item}"' not in page2
        bad = c.post("/exp/1/answer", data={"item": re.search(r'name="item" value="(\d+)"', page2).group(1),
                                            "grade": "5", "comment": "", "csrf": csrf_of(page2)})
        assert bad.status_code == 422 and "comment is required" in bad.text and ">1 / 8<" in bad.text


def _item(c, exp=1) -> int:
    return c.get(f"/api/experiments/{exp}/queue").json()[0]["item"]


BAD_ANSWERS = [
    ({"grade": 11}, 422), ({"grade": "abc"}, 422), ({"grade": 5.5}, 422), ({"grade": None}, 422),
    ({"grade": 9, "comment": "x" * 2001}, 422), ({"grade": 5}, 422), ({"grade": 9, "wrong_step": 99}, 422),
    ({"grade": 9, "item": None, "clip": "no-such-clip"}, 404), ({"grade": 9, "item": None, "clip": "../../etc/passwd"}, 404),
    ({"grade": 9, "item": 987654}, 404), ({"grade": 9, "experiment": 99}, 404), ({"grade": 9, "experiment": "nope"}, 404),
    ({"grade": 9, "sneaky": 1}, 422), ({"grade": 9, "item": 2**70}, 422), ({"grade": 10**12}, 422),
    ({"grade": 9, "experiment": True}, 404), ({"grade": 9, "experiment": 2**70}, 404), ({"grade": 9, "experiment": None}, 404),
]


@pytest.mark.parametrize("fields, status", BAD_ANSWERS)
def test_bad_answers_are_refused_with_4xx_and_nothing_is_stored(live_server, fields, status):
    with client(live_server, "Bad") as c:
        before = count(live_server)
        payload = {"experiment": 1, "item": _item(c)}
        payload.update(fields)
        r = c.post("/api/answers", json=payload)
        assert r.status_code == status and "error" in r.json()
        assert count(live_server) == before


def test_bad_choices_and_bodies_are_refused(live_server):
    with client(live_server, "Chooser") as c:
        before = count(live_server)
        assert c.post("/api/answers", json={"experiment": 2, "item": _item(c, 2), "choice": "banana"}).status_code == 422
        assert c.post("/api/answers", json={"experiment": 3, "item": _item(c, 3), "choice": "around-000-v9"}).status_code == 422
        assert c.post("/api/answers", content=b"[1, 2", headers={"content-type": "application/json"}).status_code == 422
        assert c.post("/api/answers", json=[1, 2]).status_code == 422
        huge = {"experiment": 1, "item": _item(c), "grade": 9, "comment": "x" * 100_000}
        assert c.post("/api/answers", json=huge).status_code == 413
        csrf = c.headers["X-CSRF-Token"]
        assert c.post("/exp/1/answer", data={"item": str(_item(c)), "grade": "11", "csrf": csrf}).status_code == 422
        assert c.post("/exp/1/answer", data={"item": str(_item(c)), "grade": "abc", "csrf": csrf}).status_code == 422
        assert count(live_server) == before


def test_a_missing_or_forged_rater_token_is_refused(live_server):
    with client(live_server) as c:
        before = count(live_server)
        assert c.post("/api/answers", json={"experiment": 1, "item": 1, "grade": 9}).status_code == 401
        assert c.post("/exp/1/answer", data={"item": "1", "grade": "9", "csrf": c.headers["X-CSRF-Token"]}).status_code == 401
        c.cookies.set(COOKIE, "forged-token")
        assert c.post("/api/answers", json={"experiment": 1, "item": 1, "grade": 9}).status_code == 401
        assert c.get("/q/1/0").status_code == 401
        assert c.get("/exp/1").status_code == 303  # pages send you to sign in
        assert count(live_server) == before


TRAVERSALS = [
    "/clip/../../etc/passwd", "/clip/..%2F..%2Fetc%2Fpasswd", "/clip/%2e%2e%2f%2e%2e%2fetc%2fpasswd",
    "/clip/%252e%252e%252fetc%252fpasswd", "/clip/....//....//etc/passwd", "/clip/..", "/clip/%2e%2e",
    "/clip/around-000-v1/../../../../etc/passwd", "/clip/..%5c..%5cetc%5cpasswd", "/clip/%00passwd",
    "/static/../../../../etc/passwd", "/static/..%2f..%2f..%2f..%2fetc%2fpasswd", "/static/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
    "/static/..%2fstore.py", "/static/../store.py", "/static/%2e%2e%2f__init__.py", "/static//etc/passwd",
    "/q/1/..%2F..%2Fetc%2Fpasswd", "/q/../../etc/passwd", "/q/1/-1", "/q/1/5",
    "/results/..%2f..%2fetc%2fpasswd", "/exp/..%2f..%2fetc%2fpasswd", "/../../etc/passwd",
    "/q/99999999999999999999999/0", "/q/1/99999999999999999999", "/exp/99999999999999999999999", "/exp/-1",
]


@pytest.mark.parametrize("path", TRAVERSALS)
def test_paths_outside_the_clip_folder_are_refused(live_server, path):
    with client(live_server, "Traveller") as c:
        token = c.cookies[COOKIE]
    conn = http.client.HTTPConnection("127.0.0.1", live_server["port"], timeout=10)
    conn.request("GET", path, headers={"Cookie": f"{COOKIE}={token}"})  # sent as is, no normalisation
    resp = conn.getresponse()
    body = resp.read()
    conn.close()
    assert 400 <= resp.status < 500, (path, resp.status)
    assert b"root:" not in body and b"import sqlite3" not in body


def test_a_clip_is_served_by_id_only_from_its_manifest_folder(live_server, clips_dir):
    with experimenter(live_server) as c:
        r = c.get("/clip/around-000-v1")
        assert r.status_code == 200 and r.content == (clips_dir / "around-000-v1.mp4").read_bytes()
        assert c.get("/clip/manifest.json").status_code == 404
        assert c.get("/clip/around-000-v1.mp4").status_code == 404


def test_sql_metacharacters_round_trip_verbatim(live_server):
    name = "Robert'); DROP TABLE raters;--"
    comment = "it's \"5\"; DELETE FROM answers; -- 100% \\ ✓"
    with client(live_server, name) as c:
        r = c.post("/api/answers", json={"experiment": 1, "item": _item(c), "grade": 5, "comment": comment})
        assert r.status_code == 201
        rows = [row for row in live_server["store"].answer_rows() if row["rater"] == name]
        assert len(rows) == 1 and rows[0]["comment"] == comment
    with experimenter(live_server) as c:
        csv_text = c.get("/results/answers.csv").text
        assert "Robert'); DROP TABLE raters;--" in csv_text and "DELETE FROM answers; -- 100% \\ ✓" in csv_text


def test_resubmitting_over_http_is_idempotent(live_server):
    with client(live_server, "Repeater") as c:
        payload = {"experiment": 2, "item": _item(c, 2), "choice": "around"}
        first = c.post("/api/answers", json=payload)
        again = c.post("/api/answers", json=payload)
        assert (first.status_code, again.status_code) == (201, 200)
        assert first.json()["answer_id"] == again.json()["answer_id"] and again.json()["created"] is False
        rows = [r for r in live_server["store"].answer_rows() if r["rater"] == "Repeater"]
        assert len(rows) == 1


def test_results_json_csv_and_png(live_server):
    with client(live_server, "Resulter") as c:
        q = c.get("/api/experiments/3/queue").json()[0]
        assert q["videos"] == 2 and set(q) == {"item", "position", "videos"}  # no clip ids for raters
        assert c.post("/api/answers", json={"experiment": 3, "item": q["item"], "choice": "right"}).status_code == 201
    with experimenter(live_server) as c:
        res = c.get("/api/results").json()
        assert res["format"] == "lfo.review-results/1"
        assert res["answers"] == live_server["store"].answer_count()
        assert res["grade"]["n"] >= 1 and res["which"]["n"] >= 1 and sum(a["n"] for a in res["ab"]) >= 1
        assert len(res["which"]["matrix"]) == 5 and len(res["which"]["matrix"][0]) == 6
        page = c.get("/results").text
        assert "Fleiss" in page and "Wilson" in page and "disparity" in page
        png = c.get("/results/confusion.png")
        assert png.status_code == 200 and png.content[:8] == b"\x89PNG\r\n\x1a\n"
        versus = res["grade"]["versus"]  # progress against mean grade, per action and model version
        assert versus and sum(v["n"] for v in versus) == len({r["clip_a"] for r in live_server["store"].answer_rows()
                                                               if r["kind"] == "grade" and r["progress"] is not None})
        assert all(len(v["progress"]) == len(v["mean_grade"]) == v["n"] for v in versus)
        assert 'id="versus"' in page and c.get("/results/versus.png").content[:8] == b"\x89PNG\r\n\x1a\n"
        grades = c.get("/results/grades.csv").text.splitlines()
        assert grades[0].startswith("action,agent,model_version,n_clips") and len(grades) >= 2


def test_requests_are_logged(live_server, caplog):
    with caplog.at_level(logging.INFO, logger="lfo.review.http"):
        with experimenter(live_server) as c:
            c.get("/results")
            c.get("/clip/nope")
        deadline = time.monotonic() + 5  # the line is written once the response has gone out
        while time.monotonic() < deadline and not any("/clip/nope" in r.getMessage() for r in caplog.records):
            time.sleep(0.02)
    lines = [r.getMessage() for r in caplog.records if r.name == "lfo.review.http"]
    assert any('"GET /results" 200' in line for line in lines)
    assert any('"GET /clip/nope" 404' in line for line in lines)


def test_the_command_refuses_bad_arguments_with_one_line(tmp_path, capsys):
    from lfo.pipeline.commands import run_command
    from lfo.review.__main__ import main

    for argv, message in ([f"clips={tmp_path / 'nope'}", f"db={tmp_path / 'r.sqlite'}"], "no clips manifest"), \
                         ([f"db={tmp_path / 'empty.sqlite'}"], "no database here yet"), \
                         (["clips=x", "bogus=1"], "bogus"):
        with pytest.raises(SystemExit) as exc:
            run_command("review", main, argv)
        assert exc.value.code == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err
    assert not list(tmp_path.iterdir())  # no database file made for a command that failed its arguments
