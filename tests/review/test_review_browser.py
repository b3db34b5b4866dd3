"""A rater's session in a real browser (Debian's chromium, headless, via Playwright).

Starts the real ``python -m lfo.review`` command with an invited rater, follows the sign-in link
the command printed (name and code in its fragment), plays a clip, grades with the
keyboard, answers a which-sentence and an A/B, and, with the experimenter's token, sees all
three on the results page. With
``LFO_REVIEW_SCREENSHOTS=DIR`` it also saves a PNG of each page (the README's pictures).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from lfo.review.launch import start_server
from lfo.review.sample import make_sample_clips
from lfo.review.store import Store

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run", "--disable-quic"]
PLAYING = "(id) => { const v = document.getElementById(id); return v && v.readyState >= 2 && v.currentTime > 0.05; }"

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="needs Debian's chromium (scripts/setup.sh installs it)"),
]


def test_a_rating_session_in_the_browser(tmp_path):
    sync_api = pytest.importorskip("playwright.sync_api")
    clips = tmp_path / "clips"
    make_sample_clips(clips, layouts=2, actions=("around", "closer"), versions=("v1", "v2"), frames=24, size=192)
    db = tmp_path / "review.sqlite"
    shots = os.environ.get("LFO_REVIEW_SCREENSHOTS")
    shots = Path(shots) if shots else None
    if shots:
        shots.mkdir(parents=True, exist_ok=True)

    def snap(page, name):
        if shots:  # a palette PNG keeps the README's pictures small
            from PIL import Image

            path = shots / f"review-{name}.png"
            page.screenshot(path=str(path), full_page=True)
            Image.open(path).convert("RGB").quantize(colors=96).save(path, optimize=True)

    with start_server(db, clips, raters=["Tess O'Hara"]) as server, sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 900, "height": 720})
            requested = []
            page.on("request", lambda r: requested.append(r.url))
            expect = sync_api.expect

            # sign in: the invitation link fills the form, and its fragment leaves the address bar
            link = next(line.split("  ")[-1] for line in server.log.read_text().splitlines() if "invited Tess" in line)
            assert link.startswith(server.url + "/#name=")
            page.goto(link)
            expect(page.locator("#name")).to_have_value("Tess O'Hara")
            expect(page.locator("#code")).to_have_value(server.codes["Tess O'Hara"])
            assert "#" not in page.url and "code" not in page.url
            snap(page, "signin")
            page.focus("#code")
            page.keyboard.press("Enter")
            expect(page.locator(".experiments")).to_contain_text("0 / 8")

            # grade: open with key 1, the clip plays, 5 needs a comment, then Ctrl+Enter submits
            page.keyboard.press("1")
            page.wait_for_url("**/exp/1")
            page.wait_for_function(PLAYING, arg="v0", timeout=20000)
            expect(page.locator("#progress")).to_have_text("0 / 8")
            page.keyboard.press("5")
            expect(page.locator("#comment")).to_have_attribute("required", "")
            page.keyboard.press("Enter")  # refused by the browser: the comment is missing, and it gets the focus
            expect(page.locator("#progress")).to_have_text("0 / 8")
            expect(page.locator("#comment")).to_be_focused()
            page.keyboard.type("A stops short; it doesn't go all the way round")
            snap(page, "grade")
            page.keyboard.press("Control+Enter")
            expect(page.locator("#progress")).to_have_text("1 / 8")
            page.wait_for_function(PLAYING, arg="v0", timeout=20000)
            page.select_option("#wrong_step", "1")  # interactive feedback: it went wrong at step 2
            page.keyboard.press("t")
            page.keyboard.press("ArrowLeft")  # 10 -> 9
            page.keyboard.press("c")  # c: write a comment; Escape: back to the shortcuts
            page.keyboard.type("fine")
            page.keyboard.press("Escape")
            page.keyboard.press("Enter")
            expect(page.locator("#progress")).to_have_text("2 / 8")

            # which sentence: five sentences + none, no hint; key 5 = "Slide A around B"
            page.goto(server.url + "/")
            page.keyboard.press("2")
            page.wait_for_url("**/exp/2")
            page.wait_for_function(PLAYING, arg="v0", timeout=20000)
            expect(page.locator(".choice")).to_have_count(6)
            assert page.locator("#sentence").count() == 0
            snap(page, "which")
            page.keyboard.press("5")
            expect(page.locator("#progress")).to_have_text("1 / 8")

            # A/B: both clips play; the left one wins
            page.goto(server.url + "/")
            page.keyboard.press("3")
            page.wait_for_url("**/exp/3")
            page.wait_for_function(PLAYING, arg="v0", timeout=20000)
            page.wait_for_function(PLAYING, arg="v1", timeout=20000)
            expect(page.locator("legend")).to_have_text("Which one better shows the sentence?")
            snap(page, "ab")
            page.keyboard.press("ArrowLeft")
            expect(page.locator("#progress")).to_have_text("1 / 4")

            # results: the experimenter's token first, then all three experiments show up
            page.goto(server.url + "/results")
            expect(page.locator("#token")).to_be_visible()
            page.fill("#token", server.token)
            page.keyboard.press("Enter")
            page.wait_for_url("**/results")
            expect(page.locator("#grade-results")).to_contain_text("2 grades")
            expect(page.locator("#which-results")).to_contain_text("1 answers on 1 clips")
            expect(page.locator("#ab-results tbody tr")).to_have_count(1)
            expect(page.locator("#ab-results tbody td").nth(3)).to_have_text("1")
            page.wait_for_function("() => { const i = document.querySelector('#which-results img');"
                                   " return i && i.complete && i.naturalWidth > 0; }")
            snap(page, "results")

            # stop and come back: a fresh browser, the same name, the progress is still there
            again = browser.new_page()
            again.goto(server.url + "/")
            again.fill("#name", "Tess O'Hara")
            again.fill("#code", server.codes["Tess O'Hara"].upper().replace("-", " "))  # read out, typed loosely
            again.keyboard.press("Enter")
            expect(again.locator(".experiments")).to_contain_text("2 / 8")
            expect(again.locator(".experiments")).to_contain_text("1 / 4")
            assert requested and all(u.startswith(server.url) for u in requested), "fetched something off the server"
        finally:
            browser.close()
        assert f"open {server.url}/" in server.log.read_text()  # the command prints the URL
        assert '"POST /api/answers"' not in server.log.read_text() and '"GET /exp/1" 200' in server.log.read_text()

    s = Store(db)
    rows = {(r["kind"], r["grade"], r["choice"], r["wrong_step"], r["comment"]) for r in s.answer_rows()}
    assert ("grade", 5, None, None, "A stops short; it doesn't go all the way round") in rows
    assert ("grade", 9, None, 1, "fine") in rows
    assert ("which", None, "around", None, "") in rows
    ab = [r for r in s.answer_rows() if r["kind"] == "ab"]
    assert len(ab) == 1 and ab[0]["choice"] == (ab[0]["clip_b"] if ab[0]["swapped"] else ab[0]["clip_a"])
    assert {r["rater"] for r in s.answer_rows()} == {"Tess O'Hara"}
    assert s.integrity_check() == "ok"
