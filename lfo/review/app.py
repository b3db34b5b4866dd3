"""The rater web app: sign in, three experiments (grade, which sentence, A/B), results.

Server-rendered (Jinja2) pages with plain CSS/JS from ``static/`` — nothing from a CDN, so it
runs on a lab machine with no network. Every answer goes through :meth:`Store.submit`, which
validates before it writes; a bad value is a 4xx and nothing is stored.

Experiment pages play clips through opaque per-queue URLs (``/q/<queue id>/<k>``) so neither
the clip id (which names the action and model version) nor the A/B order leaks to the rater;
``/clip/<id>`` serves a clip by id for the results pages. Both only ever serve a file a
manifest listed, from that manifest's folder.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Any

from fastapi import Body, FastAPI, Form, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, RedirectResponse
from fastapi.staticfiles import StaticFiles
from fastapi.templating import Jinja2Templates
from starlette.exceptions import HTTPException as StarletteHTTPException

from lfo.review import results as results_mod
from lfo.review.store import Experiment, NotFound, Rater, Store, Unauthorized
from lfo.review.validation import COMMENT_REQUIRED, MAX_COMMENT, MAX_NAME, default_sentences
from lfo.utils.errors import InputError

HERE = Path(__file__).resolve().parent
COOKIE = "lfo_rater"
#: Largest request body accepted (a comment is at most 2000 characters).
MAX_BODY = 64 * 1024
log = logging.getLogger("lfo.review.http")

QUESTIONS = {
    "grade": "On a scale of 0 to 10, how well does the video show the sentence?",
    "which": "Which sentence does the video show?",
    "ab": "Which one better shows the sentence?",
}


class RequestGuard:
    """ASGI middleware: refuse oversized or unsized POST bodies (413/411) and log every request."""

    def __init__(self, app, max_body: int = MAX_BODY):
        self.app, self.max_body = app, max_body

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        t0 = time.perf_counter()
        status = {"code": 0}

        async def send_logged(message):
            if message["type"] == "http.response.start":
                status["code"] = message["status"]
            await send(message)

        try:
            headers = dict(scope.get("headers") or [])
            length = headers.get(b"content-length")
            if scope["method"] in ("POST", "PUT", "PATCH"):
                if length is None or not length.isdigit():
                    return await _plain_response(send_logged, 411, b"a request body needs a Content-Length")
                if int(length) > self.max_body:
                    return await _plain_response(send_logged, 413, b"request body too large")
            await self.app(scope, receive, send_logged)
        finally:
            client = scope.get("client") or ("-", 0)
            path = scope.get("path", "")
            log.info('%s "%s %s" %s %.1fms', client[0], scope["method"], path, status["code"],
                     1000 * (time.perf_counter() - t0))


async def _plain_response(send, code: int, body: bytes) -> None:
    await send({"type": "http.response.start", "status": code,
                "headers": [(b"content-type", b"text/plain; charset=utf-8"), (b"content-length", str(len(body)).encode())]})
    await send({"type": "http.response.body", "body": body})


def create_app(store: Store) -> FastAPI:
    """The FastAPI app bound to ``store`` (one store per app; no module-level state)."""
    app = FastAPI(title="lfo review", docs_url=None, redoc_url=None, openapi_url=None)
    templates = Jinja2Templates(directory=str(HERE / "templates"))
    templates.env.globals.update(MAX_COMMENT=MAX_COMMENT, MAX_NAME=MAX_NAME, QUESTIONS=QUESTIONS)
    app.mount("/static", StaticFiles(directory=str(HERE / "static")), name="static")
    app.add_middleware(RequestGuard)
    app.include_router(results_mod.router(store, templates))

    def current_rater(request: Request) -> Rater:
        return store.rater(request.cookies.get(COOKIE))

    def page(request: Request, name: str, context: dict, status: int = 200) -> HTMLResponse:
        return templates.TemplateResponse(request, name, context, status_code=status)

    # ---------------------------------------------------------------- errors
    def error_response(request: Request, status: int, message: str):
        if request.url.path.startswith("/api/"):
            return JSONResponse({"error": message}, status_code=status)
        return page(request, "error.html", {"status": status, "message": message}, status)

    @app.exception_handler(InputError)
    async def input_error(request: Request, exc: InputError):
        status = 404 if isinstance(exc, NotFound) else 401 if isinstance(exc, Unauthorized) else 422
        return error_response(request, status, str(exc))

    @app.exception_handler(RequestValidationError)
    async def validation_error(request: Request, exc: RequestValidationError):
        first = exc.errors()[0] if exc.errors() else {}
        where = ".".join(str(p) for p in first.get("loc", ()))
        return error_response(request, 422, f"bad request: {where}: {first.get('msg', 'invalid')}")

    @app.exception_handler(StarletteHTTPException)
    async def http_error(request: Request, exc: StarletteHTTPException):
        return error_response(request, exc.status_code, str(exc.detail))

    # ---------------------------------------------------------------- sign in
    @app.get("/", response_class=HTMLResponse)
    def home(request: Request):
        try:
            rater = current_rater(request)
        except Unauthorized:
            return page(request, "signin.html", {})
        rows = []
        for exp in store.experiments():
            done, total = store.progress(rater, exp)
            rows.append({"exp": exp, "done": done, "total": total})
        return page(request, "home.html", {"rater": rater, "rows": rows})

    @app.post("/signin")
    def signin(request: Request, name: str = Form("")):
        try:
            rater = store.sign_in(name)
        except InputError as exc:
            return page(request, "signin.html", {"error": str(exc), "name": name[:MAX_NAME]}, 422)
        resp = RedirectResponse("/", status_code=303)
        _set_cookie(resp, rater)
        return resp

    @app.post("/signout")
    def signout():
        resp = RedirectResponse("/", status_code=303)
        resp.delete_cookie(COOKIE)
        return resp

    @app.post("/api/signin")
    def api_signin(payload: dict = Body(...)):
        rater = store.sign_in(payload.get("name"))
        resp = JSONResponse({"rater": rater.id, "name": rater.name, "token": rater.token})
        _set_cookie(resp, rater)
        return resp

    # ---------------------------------------------------------------- experiments
    @app.get("/exp/{exp_id}", response_class=HTMLResponse)
    def experiment_page(request: Request, exp_id: int):
        try:
            rater = current_rater(request)
        except Unauthorized:
            return RedirectResponse("/", status_code=303)
        exp = store.experiment(exp_id)
        return render_item(request, rater, exp)

    def render_item(request: Request, rater: Rater, exp: Experiment, error: str | None = None,
                    form: dict | None = None, status: int = 200) -> HTMLResponse:
        done, total, item = store.status(rater, exp)
        ctx: dict[str, Any] = {"rater": rater, "exp": exp, "done": done, "total": total, "error": error,
                               "form": form or {}, "question": QUESTIONS[exp.kind]}
        if item is None:
            return page(request, "done.html", ctx, status)
        ctx["item"] = item
        ctx["videos"] = [f"/q/{item.queue_id}/{k}" for k in range(len(item.shown))]
        clip = store.clip(item.clip_a)
        ctx["sentence"] = clip["sentence"]
        if exp.kind == "grade":
            ctx["steps"] = _step_times(clip)
            ctx["comment_range"] = (COMMENT_REQUIRED[0], COMMENT_REQUIRED[-1])
        elif exp.kind == "which":
            ctx["sentences"] = default_sentences()
        return page(request, f"{exp.kind}.html", ctx, status)

    @app.post("/exp/{exp_id}/answer")
    def answer_form(request: Request, exp_id: int, item: str = Form(""), grade: str = Form(""),
                    choice: str = Form(""), comment: str = Form(""), wrong_step: str = Form(""),
                    seconds: str = Form("")):
        rater = current_rater(request)
        exp = store.experiment(exp_id)
        try:
            store.submit(rater, exp, item=item, grade=grade or None, choice=choice or None, comment=comment,
                         wrong_step=wrong_step or None, seconds=seconds or None)
        except NotFound:
            raise
        except InputError as exc:
            form = {"grade": grade, "comment": comment[:MAX_COMMENT], "wrong_step": wrong_step}
            return render_item(request, rater, exp, error=str(exc), form=form, status=422)
        return RedirectResponse(f"/exp/{exp.id}", status_code=303)

    @app.post("/api/answers")
    def api_answer(request: Request, payload: dict = Body(...)):
        rater = current_rater(request)
        exp = store.experiment(payload.get("experiment"))
        known = {"experiment", "item", "clip", "grade", "choice", "comment", "wrong_step", "seconds"}
        extra = set(payload) - known
        if extra:
            raise InputError(f"unknown fields {sorted(extra)}; expected {sorted(known)}")
        sub = store.submit(rater, exp, **{k: payload.get(k) for k in known - {"experiment"}})
        return JSONResponse({"answer_id": sub.answer_id, "created": sub.created}, status_code=201 if sub.created else 200)

    @app.get("/api/experiments")
    def api_experiments(request: Request):
        rater = current_rater(request)
        out = []
        for exp in store.experiments():
            done, total, nxt = store.status(rater, exp)
            out.append({"id": exp.id, "name": exp.name, "kind": exp.kind, "title": exp.title, "done": done,
                        "total": total, "next_item": None if nxt is None else nxt.item_id})
        return out

    @app.get("/api/experiments/{exp_id}/queue")
    def api_queue(request: Request, exp_id: int):
        rater = current_rater(request)
        exp = store.experiment(exp_id)
        # items and their order only: clip ids would tell the rater the action and model version
        return [{"item": q.item_id, "position": q.position, "videos": len(q.shown)} for q in store.queue(rater, exp)]

    # ---------------------------------------------------------------- media
    @app.get("/q/{queue_id}/{k}")
    def queue_video(request: Request, queue_id: int, k: int):
        rater = current_rater(request)
        item = store.queue_item(rater, queue_id)
        if not 0 <= k < len(item.shown):
            raise NotFound(f"no video {k} for this item")
        return _video(store.clip_file(item.shown[k]))

    @app.get("/clip/{clip_id}")
    def clip_video(clip_id: str):
        return _video(store.clip_file(clip_id))

    return app


def _video(path: Path) -> FileResponse:
    media = "video/mp4" if path.suffix.lower() == ".mp4" else "video/webm" if path.suffix.lower() == ".webm" else None
    return FileResponse(path, media_type=media or "application/octet-stream",
                        headers={"Cache-Control": "private, max-age=3600"})


def _set_cookie(resp, rater: Rater) -> None:
    resp.set_cookie(COOKIE, rater.token, max_age=60 * 60 * 24 * 30, httponly=True, samesite="lax", path="/")


def _step_times(clip: dict) -> list[dict]:
    """The clip's steps with the video time each ends at (to mark where it went wrong)."""
    from lfo.core.demonstration import Demonstration

    traj = clip.get("trajectory")
    if not traj or not traj.get("steps"):
        return []
    try:
        demo = Demonstration.from_json(traj, where=f"clip {clip['id']}")
        ends = demo.step_frame_ends()
    except InputError:
        return []
    fps = float(demo.fps or 30)
    out, t0 = [], 0.0
    for k, end in enumerate(ends):
        t1 = end / fps
        out.append({"index": k, "start": t0, "end": t1, "ok": demo.steps[k].ok})
        t0 = t1
    return out
