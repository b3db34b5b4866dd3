"""ASGI middleware in front of every route: Host allow-list, body limits, origin and CSRF checks, headers.

One place for what every request must pass before a route sees it, so no route can forget:

- ``Host`` must be one the server answers to (127.0.0.1, localhost, the configured host and
  ``allowed_hosts``): a DNS-rebinding page that makes a browser talk to the lab machine under
  another name gets 400;
- a state-changing request (POST, ...) needs a ``Content-Length`` within :data:`MAX_BODY`, and its
  body must arrive within ``body_timeout_s`` (408 otherwise, so a stalled client cannot hold a
  connection); its ``Origin`` (or ``Referer``) must be this server, and it must carry the CSRF
  token of this browser (form field ``csrf`` or header ``X-CSRF-Token``; 403 otherwise);
- every response gets Content-Security-Policy (self only), ``nosniff``, ``DENY`` framing, a
  same-origin referrer policy and ``Cache-Control: no-store`` unless the route set its own.

The CSRF token is an HMAC of a random per-browser cookie (:data:`CSRF_COOKIE`, set on the first
response that lacks it) under the server's secret; pages get it from :func:`csrf_token`.
"""

from __future__ import annotations

import asyncio
import logging
import secrets
import time
from urllib.parse import parse_qs, urlsplit

from lfo.review import access

log = logging.getLogger("lfo.review.http")

CSRF_COOKIE = "lfo_csrf"
CSRF_FIELD = "csrf"
CSRF_HEADER = b"x-csrf-token"
#: Largest request body accepted (a comment is at most 2000 characters).
MAX_BODY = 64 * 1024
#: Seconds a client has to send a whole request body.
BODY_TIMEOUT_S = 10.0
SAFE_METHODS = ("GET", "HEAD", "OPTIONS")
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")
HEADERS = [
    (b"content-security-policy", b"default-src 'self'; img-src 'self' data:; media-src 'self'; object-src 'none'; "
                                 b"base-uri 'none'; form-action 'self'; frame-ancestors 'none'"),
    (b"x-content-type-options", b"nosniff"),
    (b"x-frame-options", b"DENY"),
    (b"referrer-policy", b"same-origin"),
    (b"cross-origin-opener-policy", b"same-origin"),
]


def csrf_token(request) -> str:
    """The CSRF token of the browser making ``request`` (what its forms and API calls must send)."""
    state = request.scope.get("state") or {}
    return access.derive(state["csrf_secret"], "csrf", state["csrf_seed"])


def hostname(host_header: str) -> str:
    """The host part of a ``Host`` header or URL netloc (``[::1]:8000`` -> ``::1``), lower case."""
    host = host_header.strip().lower()
    if host.startswith("["):
        return host[1:host.find("]")] if "]" in host else ""
    return host.rsplit(":", 1)[0] if host.count(":") == 1 else host


class Guard:
    """The middleware; ``hosts`` are the host names (no ports) the server answers to."""

    def __init__(self, app, secret: bytes, hosts, max_body: int = MAX_BODY, body_timeout_s: float = BODY_TIMEOUT_S):
        self.app, self.secret, self.max_body, self.body_timeout_s = app, secret, max_body, body_timeout_s
        self.hosts = frozenset(h.lower() for h in hosts)

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        t0 = time.perf_counter()
        status = {"code": 0}
        headers = {k.lower(): v.decode("latin-1") for k, v in scope.get("headers") or []}
        seed = _cookie(headers.get(b"cookie", ""), CSRF_COOKIE)
        new_seed = None
        if not seed or len(seed) > 100:
            seed = new_seed = secrets.token_urlsafe(24)
        scope.setdefault("state", {}).update(csrf_secret=self.secret, csrf_seed=seed)
        secure = scope.get("scheme") == "https"

        async def send_guarded(message):
            if message["type"] == "http.response.start":
                status["code"] = message["status"]
                out = list(message.get("headers") or [])
                present = {k.lower() for k, _ in out}
                out += [h for h in HEADERS if h[0] not in present]
                if b"cache-control" not in present:
                    out.append((b"cache-control", b"no-store"))
                if new_seed:
                    flags = "; Secure" if secure else ""
                    out.append((b"set-cookie", f"{CSRF_COOKIE}={new_seed}; Path=/; HttpOnly; SameSite=Strict{flags}".encode()))
                message = dict(message, headers=out)
            await send(message)

        try:
            refusal = self._check_host(headers)
            body = None
            if refusal is None and scope["method"] not in SAFE_METHODS:
                refusal, body = await self._check_unsafe(scope, headers, receive, seed, new_seed)
            if refusal is not None:
                return await _plain(send_guarded, *refusal)
            if body is not None:
                receive = _replay(body, receive)
            await self.app(scope, receive, send_guarded)
        finally:
            client = scope.get("client") or ("-", 0)
            log.info('%s "%s %s" %s %.1fms', client[0], scope["method"], scope.get("path", ""), status["code"],
                     1000 * (time.perf_counter() - t0))

    def _check_host(self, headers: dict) -> tuple[int, str] | None:
        host = headers.get(b"host", "")
        if hostname(host) not in self.hosts:
            return 400, f"unknown Host {host[:80]!r}: this server answers to {', '.join(sorted(self.hosts))}"
        return None

    async def _check_unsafe(self, scope, headers: dict, receive, seed: str, new_seed: str | None):
        length = headers.get(b"content-length")
        if length is None or not length.isascii() or not length.isdigit() or len(length) > 12:
            return (411, "a request body needs a Content-Length"), None
        if int(length) > self.max_body:
            return (413, "request body too large"), None
        origin = headers.get(b"origin") or headers.get(b"referer")
        if origin is not None and urlsplit(origin).netloc.lower() != headers.get(b"host", "").lower():
            return (403, "cross-origin request refused (Origin is not this server)"), None
        try:
            body = await asyncio.wait_for(_read_body(receive, self.max_body), timeout=self.body_timeout_s)
        except asyncio.TimeoutError:
            return (408, f"request body not received within {self.body_timeout_s:g} s"), None
        if body is None:
            return (400, "the client went away"), None
        if len(body) > self.max_body:
            return (413, "request body too large"), None
        presented = headers.get(CSRF_HEADER)
        if presented is None and headers.get(b"content-type", "").startswith("application/x-www-form-urlencoded"):
            presented = (parse_qs(body.decode("latin-1"), max_num_fields=50).get(CSRF_FIELD) or [None])[0]
        if new_seed or not access.same(presented, access.derive(self.secret, "csrf", seed)):
            return (403, "missing or wrong CSRF token: reload the page and try again"), None
        return None, body


def _cookie(header: str, name: str) -> str | None:
    for part in header.split(";"):
        key, _, value = part.strip().partition("=")
        if key == name:
            return value
    return None


async def _read_body(receive, limit: int) -> bytes | None:
    """The whole request body (stops early once past ``limit``); None if the client disconnected."""
    chunks, size = [], 0
    while True:
        message = await receive()
        if message["type"] == "http.disconnect":
            return None
        chunk = message.get("body", b"")
        chunks.append(chunk)
        size += len(chunk)
        if size > limit or not message.get("more_body"):
            return b"".join(chunks)


def _replay(body: bytes, receive):
    """A ``receive`` that hands the app the body already read, then the client's later messages."""
    sent = False

    async def replay():
        nonlocal sent
        if not sent:
            sent = True
            return {"type": "http.request", "body": body, "more_body": False}
        return await receive()

    return replay


async def _plain(send, code: int, text: str) -> None:
    body = text.encode()
    await send({"type": "http.response.start", "status": code,
                "headers": [(b"content-type", b"text/plain; charset=utf-8"), (b"content-length", str(len(body)).encode()),
                            (b"connection", b"close")]})
    await send({"type": "http.response.body", "body": body})
