"""The rater web app: sign in, three experiments (grade, which sentence, A/B), results.

Server-rendered (Jinja2) pages with plain CSS/JS from ``static/`` — nothing from a CDN, so it
runs on a lab machine with no network. Every answer goes through :meth:`Store.submit`, which
validates before it writes; a bad value is a 4xx and nothing is stored.

Experiment pages play clips through opaque per-queue URLs (``/q/<queue id>/<k>``) so neither
the clip id (which names the action and model version) nor the A/B order leaks to the rater;
``/clip/<id>`` serves a clip by id to the experimenter only. Both only ever serve a file a
manifest listed, from that manifest's folder. Who may sign in and see what is
:mod:`lfo.review.access`; what every request must pass first is :mod:`lfo.review.guard`.
"""

from __future__ import annotations

import secrets
from pathlib import Path
from typing import Any, Iterable

from fastapi import Body, FastAPI, Form, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, RedirectResponse
from fastapi.staticfiles import StaticFiles
from fastapi.templating import Jinja2Templates
from starlette.exceptions import HTTPException as StarletteHTTPException

from lfo.review import access
from lfo.review import results as results_mod
from lfo.review.guard import BODY_TIMEOUT_S, LOCAL_HOSTS, Guard, csrf_token
from lfo.review.store import Experiment, NotFound, Rater, Store, Unauthorized
from lfo.review.validation import COMMENT_REQUIRED, MAX_COMMENT, MAX_NAME, default_sentences
from lfo.utils.errors import InputError

HERE = Path(__file__).resolve().parent
COOKIE = "lfo_rater"
EXPERIMENTER_COOKIE = "lfo_experimenter"

QUESTIONS = {
    "grade": "On a scale of 0 to 10, how well does the video show the sentence?",
    "which": "Which sentence does the video show?",
    "ab": "Which one better shows the sentence?",
}


class TooManyAttempts(InputError):
    """Too many failed sign-ins from this client (the web app answers 429)."""

    def __init__(self, wait_s: float):
        self.wait_s = wait_s
        super().__init__(f"too many failed sign-ins: wait {int(wait_s) + 1} s")


def create_app(store: Store, experimenter_token: str | None = None, hosts: Iterable[str] = (),
               body_timeout_s: float = BODY_TIMEOUT_S, limiter: access.FailureLimiter | None = None) -> FastAPI:
    """The FastAPI app bound to ``store`` (one store per app; no module-level state).

    Args:
        experimenter_token: what the results, the exports and clips by id need (a random one if
            None: read it back from ``app.state.experimenter_token``).
        hosts: host names the server answers to besides 127.0.0.1, localhost and ::1.
        body_timeout_s: seconds a client has to send a request body.
        limiter: counts failed sign-ins (a fresh one if None).
    """
    app = FastAPI(title="lfo review", docs_url=None, redoc_url=None, openapi_url=None)
    secret = store.secret()
    token = experimenter_token or secrets.token_urlsafe(24)
    app.state.experimenter_token = token
    experimenter_cookie = access.derive(secret, "experimenter", token)
    limiter = limiter or access.FailureLimiter()
    templates = Jinja2Templates(directory=str(HERE / "templates"))
    templates.env.globals.update(MAX_COMMENT=MAX_COMMENT, MAX_NAME=MAX_NAME, QUESTIONS=QUESTIONS, csrf_token=csrf_token)
    app.mount("/static", StaticFiles(directory=str(HERE / "static")), name="static")
    app.add_middleware(Guard, secret=secret, hosts=(*LOCAL_HOSTS, *hosts), body_timeout_s=body_timeout_s)

    def current_rater(request: Request) -> Rater:
        return store.rater(request.cookies.get(COOKIE))

    def is_experimenter(request: Request) -> bool:
        bearer = request.headers.get("authorization", "")
        if bearer.lower().startswith("bearer "):
            return access.same(bearer[7:].strip(), token)
        return access.same(request.cookies.get(EXPERIMENTER_COOKIE), experimenter_cookie)

    def require_experimenter(request: Request) -> None:
        if not is_experimenter(request):
            raise Unauthorized("the results need the experimenter's token (printed when the server started)")

    def check_attempts(request: Request, name: object) -> tuple[str, str]:
        client = (request.client.host if request.client else "-")
        keys = (f"client:{client}", f"client:{client}:name:{str(name)[:MAX_NAME]}")
        wait = max(limiter.blocked(keys[0], access.MAX_FAILURES_PER_CLIENT),
                   limiter.blocked(keys[1], access.MAX_FAILURES_PER_NAME))
        if wait > 0:
            raise TooManyAttempts(wait)
        return keys

    def sign_in(request: Request, name: object, code: object) -> Rater:
        keys = check_attempts(request, name)
        try:
            return store.sign_in(name, code)
        except Unauthorized:
            for key in keys:
                limiter.fail(key)
            raise

    app.include_router(results_mod.router(store, templates, require_experimenter))

    def page(request: Request, name: str, context: dict, status: int = 200) -> HTMLResponse:
        return templates.TemplateResponse(request, name, context, status_code=status)

    # ---------------------------------------------------------------- errors
    def error_response(request: Request, status: int, message: str):
        if request.url.path.startswith("/api/"):
            return JSONResponse({"error": message}, status_code=status)
        return page(request, "error.html", {"status": status, "message": message}, status)

    @app.exception_handler(InputError)
    async def input_error(request: Request, exc: InputError):
        status = (404 if isinstance(exc, NotFound) else 401 if isinstance(exc, Unauthorized)
                  else 429 if isinstance(exc, TooManyAttempts) else 422)
        resp = error_response(request, status, str(exc))
        if isinstance(exc, TooManyAttempts):
            resp.headers["Retry-After"] = str(int(exc.wait_s) + 1)
        return resp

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
        for exp in store.experiments(raters=True):
            done, total = store.progress(rater, exp)
            rows.append({"exp": exp, "done": done, "total": total})
        return page(request, "home.html", {"rater": rater, "rows": rows})

    @app.post("/signin")
    def signin(request: Request, name: str = Form(""), code: str = Form("")):
        try:
            rater = sign_in(request, name, code)
        except TooManyAttempts:
            raise
        except InputError as exc:
            return page(request, "signin.html", {"error": str(exc), "name": name[:MAX_NAME]}, 401)
        resp = RedirectResponse("/", status_code=303)
        _set_cookie(resp, request, COOKIE, rater.token)
        return resp

    @app.post("/signout")
    def signout(request: Request):
        resp = RedirectResponse("/", status_code=303)
        for name in (COOKIE, EXPERIMENTER_COOKIE):
            resp.delete_cookie(name, path="/", httponly=True, samesite="strict", secure=request.url.scheme == "https")
        return resp

    @app.get("/api/session")
    def api_session(request: Request):
        """The CSRF token an API client sends as ``X-CSRF-Token`` (and who is signed in)."""
        try:
            name = current_rater(request).name
        except Unauthorized:
            name = None
        return {"csrf": csrf_token(request), "rater": name, "experimenter": is_experimenter(request)}

    @app.post("/api/signin")
    def api_signin(request: Request, payload: dict = Body(...)):
        rater = sign_in(request, payload.get("name"), payload.get("code"))
        resp = JSONResponse({"rater": rater.id, "name": rater.name})
        _set_cookie(resp, request, COOKIE, rater.token)
        return resp

    @app.post("/experimenter")
    def experimenter_signin(request: Request, token: str = Form(""), next: str = Form("/results")):
        keys = check_attempts(request, "experimenter")
        if not access.same(token.strip(), app.state.experimenter_token):
            for key in keys:
                limiter.fail(key)
            return page(request, "experimenter.html", {"error": "wrong experimenter token"}, 401)
        resp = RedirectResponse(next if next in results_mod.PAGES else "/results", status_code=303)
        _set_cookie(resp, request, EXPERIMENTER_COOKIE, experimenter_cookie)
        return resp

    # ---------------------------------------------------------------- experiments
    @app.get("/exp/{exp_id}", response_class=HTMLResponse)
    def experiment_page(request: Request, exp_id: int):
        try:
            rater = current_rater(request)
        except Unauthorized:
            return RedirectResponse("/", status_code=303)
        exp = store.experiment(exp_id, raters=True)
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
        exp = store.experiment(exp_id, raters=True)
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
        exp = store.experiment(payload.get("experiment"), raters=True)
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
        for exp in store.experiments(raters=True):
            done, total, nxt = store.status(rater, exp)
            out.append({"id": exp.id, "name": exp.name, "kind": exp.kind, "title": exp.title, "done": done,
                        "total": total, "next_item": None if nxt is None else nxt.item_id})
        return out

    @app.get("/api/experiments/{exp_id}/queue")
    def api_queue(request: Request, exp_id: int):
        rater = current_rater(request)
        exp = store.experiment(exp_id, raters=True)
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
    def clip_video(request: Request, clip_id: str):
        require_experimenter(request)  # by id only for the experimenter: a rater could match bytes and unblind
        return _video(store.clip_file(clip_id))

    return app


def _video(path: Path) -> FileResponse:
    media = "video/mp4" if path.suffix.lower() == ".mp4" else "video/webm" if path.suffix.lower() == ".webm" else None
    return FileResponse(path, media_type=media or "application/octet-stream",
                        headers={"Cache-Control": "private, max-age=3600"})


def _set_cookie(resp, request: Request, name: str, value: str) -> None:
    """HttpOnly, SameSite=Strict, Secure behind https; 30 days, so a rater can come back tomorrow."""
    resp.set_cookie(name, value, max_age=60 * 60 * 24 * 30, httponly=True, samesite="strict", path="/",
                    secure=request.url.scheme == "https")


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
