"""The review app under attack, over real HTTP: impersonation, CSRF, foreign hosts, the
experimenter's results, headers, formula cells, inputs that used to be 500s, stalled bodies.

Each test drives a real uvicorn server on a free port (``serve``), as a browser or a script
on another origin would; what is refused must leave the database as it was.
"""

from __future__ import annotations

import contextlib
import csv
import http.client
import io
import os
import re
import socket
import stat
import subprocess
import sys
import threading
import time

import httpx
import pytest

from lfo.review import access
from lfo.review import client as review_client
from lfo.review.app import COOKIE, EXPERIMENTER_COOKIE, create_app
from lfo.review.launch import free_port
from lfo.review.store import Store

TOKEN = "a-long-experimenter-token-for-tests"


@contextlib.contextmanager
def serve(store: Store, **kwargs):
    """``create_app(store, **kwargs)`` under uvicorn in a thread; yields the base URL."""
    import uvicorn

    port = free_port()
    app = create_app(store, experimenter_token=TOKEN, **kwargs)
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning", access_log=False))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started and time.monotonic() < deadline:
        time.sleep(0.02)
    assert server.started
    try:
        yield f"http://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        thread.join(timeout=10)


@pytest.fixture(scope="module")
def site(tmp_path_factory, clips_dir):
    store = Store(tmp_path_factory.mktemp("security") / "review.sqlite")
    store.ensure_default_experiments(store.add_manifest(clips_dir))
    codes = dict(store.invite(["alice", "bob"]))
    with serve(store, body_timeout_s=1.0) as url:
        yield {"url": url, "store": store, "codes": codes, "port": int(url.rsplit(":", 1)[1])}


def answers(site) -> int:
    return site["store"].answer_count()


def raw(site, method: str, path: str, headers: dict | None = None, body: bytes = b"") -> tuple[int, dict, bytes]:
    """One request sent as is (no client-side normalisation of Host or Origin)."""
    conn = http.client.HTTPConnection("127.0.0.1", site["port"], timeout=10)
    conn.request(method, path, body=body or None, headers=headers or {})
    resp = conn.getresponse()
    out = resp.status, {k.lower(): v for k, v in resp.getheaders()}, resp.read()
    conn.close()
    return out


def test_a_name_alone_no_longer_signs_anyone_in(site):
    with review_client.session(site["url"]) as c:
        for payload in ({"name": "alice"}, {"name": "alice", "code": "aaaa-bbbb-cccc"},
                        {"name": "mallory", "code": site["codes"]["alice"]}, {"name": "alice", "code": ["x"]}):
            r = c.post("/api/signin", json=payload)
            assert r.status_code == 401 and r.json()["error"] == "unknown name or wrong access code", payload
            assert COOKIE not in c.cookies
        assert c.post("/api/answers", json={"experiment": 1, "item": 1, "grade": 9}).status_code == 401
        page = c.get("/")
        r = c.post("/signin", data={"name": "bob", "code": "nope", "csrf": c.headers["X-CSRF-Token"]})
        assert r.status_code == 401 and "wrong access code" in r.text and COOKIE not in c.cookies
    with review_client.rater(site["url"], "alice", site["codes"]["alice"]) as c:
        item = c.get("/api/experiments/1/queue").json()[0]["item"]
        assert c.post("/api/answers", json={"experiment": 1, "item": item, "grade": 8}).status_code == 201
    with review_client.rater(site["url"], "alice", site["codes"]["alice"].upper()) as c:  # again, another browser
        assert c.get("/api/experiments").json()[0]["done"] == 1  # resumes where she stopped
    assert 'name="code"' in page.text


def test_failed_sign_ins_are_rate_limited(tmp_path, clips_dir):
    store = Store(tmp_path / "r.sqlite")
    store.ensure_default_experiments(store.add_manifest(clips_dir))
    code = store.invite(["carol"])[0][1]
    with serve(store) as url, review_client.session(url) as c:
        for _ in range(access.MAX_FAILURES_PER_NAME):
            assert c.post("/api/signin", json={"name": "carol", "code": "wrong"}).status_code == 401
        blocked = c.post("/api/signin", json={"name": "carol", "code": code})  # even the right code, for now
        assert blocked.status_code == 429 and int(blocked.headers["retry-after"]) > 0
        for i in range(access.MAX_FAILURES_PER_CLIENT - access.MAX_FAILURES_PER_NAME):
            assert c.post("/api/signin", json={"name": f"guess-{i}", "code": "wrong"}).status_code == 401
        assert c.post("/api/signin", json={"name": "someone-else", "code": "x"}).status_code == 429  # this client


def test_cross_site_requests_are_refused(site):
    with review_client.rater(site["url"], "bob", site["codes"]["bob"]) as c:
        page = c.get("/exp/1").text
        item = re.search(r'name="item" value="(\d+)"', page).group(1)
        csrf = re.search(r'name="csrf" value="([0-9a-f]+)"', page).group(1)
        cookie = "; ".join(f"{k}={v}" for k, v in c.cookies.items())
    before = answers(site)
    form = {"Cookie": cookie, "Content-Type": "application/x-www-form-urlencoded"}
    body = f"item={item}&grade=9&csrf={csrf}".encode()
    host = f"127.0.0.1:{site['port']}"
    for headers, what in (({"Origin": "http://127.0.0.1:9999"}, "another local port"),
                          ({"Origin": "http://evil.example"}, "another site"),
                          ({"Origin": "null"}, "a sandboxed page"),
                          ({"Referer": "http://evil.example/x"}, "a foreign Referer")):
        status, _, text = raw(site, "POST", "/exp/1/answer", {**form, **headers}, body)
        assert status == 403 and b"cross-origin" in text, what
    for token, what in ((None, "no token"), ("0" * 64, "a wrong token")):
        forged = f"item={item}&grade=9" + ("" if token is None else f"&csrf={token}")
        status, _, _ = raw(site, "POST", "/exp/1/answer", {**form, "Origin": f"http://{host}"}, forged.encode())
        assert status == 403, what
    status, _, _ = raw(site, "POST", "/api/answers", {"Cookie": cookie, "Content-Type": "application/json"},
                       f'{{"experiment": 1, "item": {item}, "grade": 9}}'.encode())
    assert status == 403  # the JSON API needs the X-CSRF-Token header
    for path, data in (("/signin", f"name=bob&code={site['codes']['bob']}"), ("/signout", ""), ("/experimenter", f"token={TOKEN}")):
        status, _, _ = raw(site, "POST", path, {**form, "Origin": "http://evil.example"}, data.encode())
        assert status == 403, path  # login CSRF and forced sign-out too
    assert answers(site) == before
    status, _, _ = raw(site, "POST", "/exp/1/answer", {**form, "Origin": f"http://{host}"}, body)
    assert status == 303 and answers(site) == before + 1  # the same form from this server's own page works


@pytest.mark.parametrize("host", ["evil.example", "127.0.0.1.evil.example", "attacker.localhost.example", "", "[::2]"])
def test_a_foreign_host_gets_400(site, host):
    status, _, text = raw(site, "GET", "/results", {"Host": host, "Authorization": f"Bearer {TOKEN}"})
    assert status == 400 and b"unknown Host" in text and b"Fleiss" not in text


def test_the_results_are_the_experimenters_only(site, clips_dir):
    paths = ["/results", "/api/results", "/results/answers.csv", "/results/grades.csv", "/results/confusion.png",
             "/results/versus.png",
             "/clip/around-000-v1"]
    with review_client.rater(site["url"], "bob", site["codes"]["bob"]) as c:  # a signed-in rater is no experimenter
        for path in paths:
            r = c.get(path)
            assert r.status_code == 401 and b"ftyp" not in r.content and "Fleiss" not in r.text, path
        assert 'name="token"' in c.get("/results").text  # the page asks for the token
    with httpx.Client(base_url=site["url"], headers={"Authorization": "Bearer wrong-token"}) as c:
        assert all(c.get(p).status_code == 401 for p in paths)
    with review_client.experimenter(site["url"], TOKEN) as c:
        assert all(c.get(p).status_code == 200 for p in paths)
        assert c.get("/clip/around-000-v1").content == (clips_dir / "around-000-v1.mp4").read_bytes()
    with review_client.session(site["url"]) as c:  # in a browser: the token form sets an HttpOnly cookie
        csrf = c.headers["X-CSRF-Token"]
        assert c.post("/experimenter", data={"token": "wrong", "csrf": csrf}).status_code == 401
        r = c.post("/experimenter", data={"token": TOKEN, "csrf": csrf, "next": "https://evil.example/"})
        assert r.status_code == 303 and r.headers["location"] == "/results"  # no open redirect
        assert "httponly" in r.headers["set-cookie"].lower() and "samesite=strict" in r.headers["set-cookie"].lower()
        assert EXPERIMENTER_COOKIE in c.cookies and TOKEN not in r.headers["set-cookie"]
        assert "Fleiss" in c.get("/results").text


def test_every_response_carries_the_security_headers(site):
    with review_client.rater(site["url"], "bob", site["codes"]["bob"]) as c, \
            review_client.experimenter(site["url"], TOKEN) as e:
        responses = {"/": c.get("/"), "/exp/1": c.get("/exp/1"), "/api/experiments": c.get("/api/experiments"),
                     "404": c.get("/exp/999"), "/results": e.get("/results"),
                     "/results/answers.csv": e.get("/results/answers.csv"), "/api/results": e.get("/api/results")}
        for name, r in responses.items():
            h = r.headers
            assert "default-src 'self'" in h["content-security-policy"] and "frame-ancestors 'none'" in h["content-security-policy"], name
            assert h["x-content-type-options"] == "nosniff" and h["x-frame-options"] == "DENY", name
            assert h["referrer-policy"] == "same-origin" and h["cache-control"] == "no-store", name
        signin = httpx.get(site["url"] + "/")
        cookie = signin.headers["set-cookie"].lower()
        assert "httponly" in cookie and "samesite=strict" in cookie and "secure" not in cookie
    status, headers, _ = raw(site, "GET", "/", {"X-Forwarded-Proto": "https"})  # behind an https proxy on this host
    assert status == 200 and "secure" in headers["set-cookie"].lower()


def test_formula_cells_are_neutralised_in_the_csv(site):
    store = site["store"]
    name = "=HYPERLINK(\"http://evil.example\",\"x\")"
    code = store.invite([name])[0][1]
    comments = ["=1+1", "+cmd|' /C calc'!A0", "-2+3", "@SUM(A1)", "\tleading tab", "\rleading CR", "fine = fine"]
    with review_client.rater(site["url"], name, code) as c:
        queue = c.get("/api/experiments/1/queue").json()
        for q, comment in zip(queue, comments):
            assert c.post("/api/answers", json={"experiment": 1, "item": q["item"], "grade": 9,
                                                "comment": comment}).status_code == 201
    with review_client.experimenter(site["url"], TOKEN) as e:
        rows = list(csv.DictReader(io.StringIO(e.get("/results/answers.csv").text)))
    mine = [r for r in rows if "HYPERLINK" in r["rater"]]
    assert len(mine) == len(comments) and all(r["rater"] == "'" + name for r in mine)
    assert sorted(r["comment"] for r in mine) == sorted(("'" + c) if c[0] in "=+-@\t\r" else c for c in comments)
    assert store.answer_rows()[-1]["comment"] in comments  # the database keeps them verbatim


WEIRD = ["²", "١٢", "1e3", " 1", [1], ["left"], {"a": 1}, 1.5, True, None, -1, 2**80, "", "x" * 5000, "\x00"]


def test_no_input_reaches_a_500(site):
    before = answers(site)
    with review_client.rater(site["url"], "bob", site["codes"]["bob"]) as c:
        assert c.post("/api/answers", json={"experiment": "²", "item": 1, "grade": 9}).status_code == 404
        ab = c.get("/api/experiments/3/queue").json()[0]["item"]
        assert c.post("/api/answers", json={"experiment": 3, "item": ab, "choice": ["left"]}).status_code == 422
        statuses = set()
        for field in ("experiment", "item", "clip", "grade", "choice", "comment", "wrong_step", "seconds"):
            for exp in (1, 2, 3):
                for value in WEIRD:
                    payload = {"experiment": exp, "item": ab if exp == 3 else 1, "grade": 9, field: value}
                    r = c.post("/api/answers", json=payload)
                    statuses.add(r.status_code)
                    assert r.status_code < 500, (payload, r.status_code, r.text)
        for path in ("/exp/²", "/exp/1e3", "/q/²/0", "/q/1/²", "/exp/%00", "/api/experiments/²/queue"):
            assert c.get(path).status_code < 500, path
        for body in (b"[" * 100_000, b'{"a":' * 20_000, b"\xff\xfe", b"null", b'"text"'):
            r = c.post("/api/answers", content=body[:60_000], headers={"content-type": "application/json"})
            assert 400 <= r.status_code < 500, body[:10]
    assert statuses <= {200, 201, 401, 404, 413, 422} and answers(site) - before <= 3 * len(WEIRD)


def test_a_stalled_request_body_is_cut_off(site):
    t0 = time.monotonic()
    with socket.create_connection(("127.0.0.1", site["port"]), timeout=15) as s:
        s.sendall(b"POST /api/answers HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                  b"Content-Length: 1000\r\n\r\n{\"experiment\": 1")
        reply = b""
        while chunk := s.recv(4096):  # the server answers, then closes the connection
            reply += chunk
    took = time.monotonic() - t0
    assert reply.startswith(b"HTTP/1.1 408") and took < 5  # body_timeout_s=1 in this fixture


def test_the_command_invites_raters_and_prints_codes_once(tmp_path, clips_dir):
    raters = tmp_path / "raters.txt"
    raters.write_text("# day 1\nann\n\nTess O'Hara\n", encoding="utf-8")
    db, codes = tmp_path / "r.sqlite", tmp_path / "codes.csv"
    cmd = [sys.executable, "-m", "lfo.review", f"clips={clips_dir}", f"db={db}", f"raters={raters}", f"codes={codes}",
           "serve=false"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    printed = dict(re.findall(r"invited (.+?): code (\S+)", out.stdout))
    assert set(printed) == {"ann", "Tess O'Hara"}
    written = {r["name"]: r for r in csv.DictReader(codes.open(encoding="utf-8"))}
    assert {n: r["code"] for n, r in written.items()} == printed
    assert written["ann"]["link"].endswith(f"/#name=ann&code={printed['ann']}")
    assert stat.S_IMODE(os.stat(codes).st_mode) == 0o600
    store = Store(db)
    assert all(store.sign_in(n, c) for n, c in printed.items())
    assert not any(c in db.read_bytes().decode("latin-1") for c in printed.values())  # hashed only
    again = subprocess.run(cmd[:-2] + ["serve=false"], capture_output=True, text=True, timeout=120)
    assert again.returncode == 0 and "invited" not in again.stdout and "already had a code" in again.stdout
