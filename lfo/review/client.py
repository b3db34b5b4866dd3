"""A scripted client of the review app (load benchmark, durability test, API users).

What a browser does for a rater, over the JSON API: fetch the session's CSRF token once
(``GET /api/session``), send it as ``X-CSRF-Token`` with every POST, sign in with name and
access code. The experimenter's reads take the token as ``Authorization: Bearer``.
"""

from __future__ import annotations

import contextlib
from typing import Iterator

import httpx


@contextlib.contextmanager
def session(base: str, timeout: float = 60.0, **kwargs) -> Iterator[httpx.Client]:
    """An ``httpx.Client`` on ``base`` that holds this browser's cookies and sends its CSRF token."""
    with httpx.Client(base_url=base, timeout=timeout, **kwargs) as c:
        r = c.get("/api/session")
        r.raise_for_status()
        c.headers["X-CSRF-Token"] = r.json()["csrf"]
        yield c


def sign_in(c: httpx.Client, name: str, code: str) -> dict:
    """Sign ``c`` in as the invited rater ``name`` (raises on a refusal)."""
    r = c.post("/api/signin", json={"name": name, "code": code})
    r.raise_for_status()
    return r.json()


@contextlib.contextmanager
def rater(base: str, name: str, code: str, timeout: float = 60.0) -> Iterator[httpx.Client]:
    """A client signed in as ``name``."""
    with session(base, timeout=timeout) as c:
        sign_in(c, name, code)
        yield c


def experimenter(base: str, token: str, timeout: float = 60.0) -> httpx.Client:
    """A client that reads the results with the experimenter's token (use it in ``with``)."""
    return httpx.Client(base_url=base, timeout=timeout, headers={"Authorization": f"Bearer {token}"})
