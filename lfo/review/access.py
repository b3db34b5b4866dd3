"""Who may do what in the review app: access codes, the experimenter's token, CSRF tokens, rate limits.

Why each piece:

- raters are *invited*: each gets a random access code (printed once, stored only as a salted
  scrypt hash) and signs in with name + code, so knowing a rater's name is not enough to answer
  as them; unknown names and wrong codes get the same answer, in about the same time;
- the experimenter's results (and clips by id, which would undo the blinding) need a token that
  only the person who started the server knows;
- every state-changing request carries a CSRF token derived (HMAC) from a random per-browser
  cookie and the server's secret: a page on another origin can neither read nor forge it;
- failed sign-ins are counted per client and per name in a sliding window (HTTP 429 beyond it),
  so codes cannot be guessed online.
"""

from __future__ import annotations

import hashlib
import hmac
import secrets
import threading
import time
from collections import defaultdict, deque

#: scrypt work factors for access codes (about 16 MiB and a few tens of ms per check).
SCRYPT = {"n": 2**14, "r": 8, "p": 1}
#: Characters of a generated access code: no look-alikes (0/O, 1/l/I), easy to read out.
CODE_ALPHABET = "23456789abcdefghjkmnpqrstuvwxyz"
CODE_LENGTH = 12  # about 59 bits
#: Failed sign-ins allowed per client address and per name in :data:`FAIL_WINDOW_S`.
MAX_FAILURES_PER_CLIENT = 10
MAX_FAILURES_PER_NAME = 5
FAIL_WINDOW_S = 300.0


def new_code() -> str:
    """A fresh access code (grouped ``xxxx-xxxx-xxxx`` so it can be read out and typed)."""
    raw = "".join(secrets.choice(CODE_ALPHABET) for _ in range(CODE_LENGTH))
    return "-".join(raw[i:i + 4] for i in range(0, CODE_LENGTH, 4))


def normalise_code(code: str) -> str:
    """What was typed, without spaces or dashes and in lower case (so ``ABCD efgh`` works)."""
    return "".join(ch for ch in code.lower() if ch not in " -\t")


def hash_code(code: str, salt: bytes | None = None) -> str:
    """``scrypt$<salt hex>$<hash hex>`` of the normalised code."""
    salt = secrets.token_bytes(16) if salt is None else salt
    digest = hashlib.scrypt(normalise_code(code).encode(), salt=salt, dklen=32, **SCRYPT)
    return f"scrypt${salt.hex()}${digest.hex()}"


#: Checked against when the name is unknown, so that case costs what a wrong code costs.
_DUMMY = hash_code("not-a-code", salt=b"\0" * 16)


def check_code(code: object, stored: str | None) -> bool:
    """Whether ``code`` matches the stored hash (constant-time compare; False for no hash)."""
    if not isinstance(code, str) or len(code) > 100:
        code = ""
    try:
        _, salt_hex, digest_hex = (stored or _DUMMY).split("$")
        digest = hashlib.scrypt(normalise_code(code).encode(), salt=bytes.fromhex(salt_hex), dklen=32, **SCRYPT)
    except ValueError:
        return False
    return hmac.compare_digest(digest.hex(), digest_hex) and stored is not None


def derive(secret: bytes, purpose: str, value: str) -> str:
    """An HMAC-SHA256 of ``value`` for ``purpose`` (hex): CSRF tokens, the experimenter's cookie."""
    return hmac.new(secret, f"{purpose}\0{value}".encode(), hashlib.sha256).hexdigest()


def same(a: object, b: str) -> bool:
    """Constant-time equality of a presented token with the expected one."""
    return isinstance(a, str) and hmac.compare_digest(a.encode(), b.encode())


class FailureLimiter:
    """Failed attempts per key in a sliding window; :meth:`blocked` says for how long a key must wait."""

    def __init__(self, window_s: float = FAIL_WINDOW_S, clock=time.monotonic):
        self.window_s, self.clock = window_s, clock
        self._failures: dict[str, deque] = defaultdict(deque)
        self._lock = threading.Lock()

    def _trim(self, key: str, now: float) -> deque:
        q = self._failures[key]
        while q and now - q[0] > self.window_s:
            q.popleft()
        return q

    def blocked(self, key: str, limit: int) -> float:
        """Seconds until ``key`` may try again (0 when it may now)."""
        with self._lock:
            now = self.clock()
            q = self._trim(key, now)
            return 0.0 if len(q) < limit else max(0.0, self.window_s - (now - q[0]))

    def fail(self, key: str) -> None:
        with self._lock:
            now = self.clock()
            self._trim(key, now).append(now)
