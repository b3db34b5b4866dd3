"""``python -m lfo.review clips=DIR db=review.sqlite [raters=FILE] [host=127.0.0.1 port=8000]``: serve the rater app.

Checks every argument before the database is touched (a bad command creates no file), then
opens (creates, migrates) the database, registers the manifest's clips and the default
experiments (grade, which sentence, and A/B where clips of two model versions share a layout),
invites the raters of ``raters=FILE`` (each new one gets an access code and a sign-in link,
printed once), prints the URL and the experimenter's token and serves until interrupted.
Restarting never wipes answers. ``serve=false`` sets up and exits.
"""

from __future__ import annotations

import logging
import os
import socket
import sys
from pathlib import Path

from lfo.pipeline.commands import run_command
from lfo.utils.errors import InputError

#: Bounds on ``raters=FILE``: what an invitation list can ask for.
MAX_RATERS_FILE = 1 << 20
MAX_RATERS = 1000
ANY_ADDRESS = ("0.0.0.0", "::")


def read_raters(path: Path) -> list[str]:
    """Rater names, one per line (blank lines and ``#`` comments skipped), each checked."""
    from lfo.review.validation import clean_name

    try:
        if path.stat().st_size > MAX_RATERS_FILE:
            raise InputError(f"larger than {MAX_RATERS_FILE} bytes; a raters file lists names, one per line", path)
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the raters file ({exc.strerror if isinstance(exc, OSError) else exc})", path) from None
    names = []
    for n, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if line and not line.startswith("#"):
            try:
                names.append(clean_name(line))
            except InputError as exc:
                raise InputError(f"line {n}: {exc}", path) from None
    if not names or len(names) > MAX_RATERS:
        raise InputError(f"expected 1 to {MAX_RATERS} rater names, found {len(names)}", path)
    return names


def served_hosts(host: str, extra) -> list[str]:
    """Host names besides 127.0.0.1/localhost that requests may name: the bound host, or this
    machine's names and addresses when bound to every interface, and ``allowed_hosts``."""
    names = [str(h).strip().lower() for h in extra if str(h).strip()]
    if host in ANY_ADDRESS:
        try:
            hostname = socket.gethostname()
            names += [hostname, socket.getfqdn(), *socket.gethostbyname_ex(hostname)[2]]
        except OSError:
            pass
    else:
        names.append(host)
    return sorted({n.lower() for n in names})


def main(cfg) -> int:
    """Run the server described by ``cfg`` (see ``tasks/review.yaml``)."""
    from lfo.core.clips import load_manifest

    port = int(cfg.port)
    if not 0 <= port < 65536:
        raise InputError(f"port={port}: not a TCP port (0..65535)")
    if not float(cfg.body_timeout) > 0:
        raise InputError(f"body_timeout={cfg.body_timeout}: must be a positive number of seconds")
    db_path = Path(str(cfg.db)).expanduser().resolve()  # db= and codes= are checked writable already
    clips = load_manifest(Path(str(cfg.clips)).expanduser().resolve()) if cfg.clips is not None else None
    names = read_raters(Path(str(cfg.raters)).expanduser().resolve()) if cfg.raters is not None else []
    ratings_path = Path(str(cfg.ratings)).expanduser().resolve() if cfg.ratings is not None else None
    if ratings_path is not None:
        from lfo.core.ratings import load_ratings

        ratings = load_ratings(ratings_path)  # the whole file checked before the database is touched
    codes_path = Path(str(cfg.codes)).expanduser().resolve() if cfg.codes is not None else None
    token = cfg.token or os.environ.get("LFO_REVIEW_TOKEN") or None
    if token is not None and len(str(token)) < 16:
        raise InputError("token=: the experimenter's token must be at least 16 characters")

    if clips is None and cfg.serve and not db_path.exists():  # nothing to serve: refuse before making the file
        raise InputError("no database here yet: give clips=DIR (a folder with manifest.json) to start one", db_path)
    from lfo.review.store import Store

    store = Store(db_path, seed=int(cfg.seed))
    if clips is not None:
        ids = store.add_clips(clips)
        store.ensure_default_experiments(ids, per_rater=None if cfg.per_rater is None else int(cfg.per_rater))
    if ratings_path is not None:
        from lfo.review.imports import import_ratings

        got = import_ratings(store, ratings_path, ratings)
        print(f"lfo review: imported {got['added']} grades of {got['clips']} demonstrations from {ratings_path.name} "
              f"({got['already']} already there) as experiment {got['experiment']!r} (results only)", flush=True)
    if clips is None and not store.experiments(raters=True) and cfg.serve:
        raise InputError("the database has no experiments yet: give clips=DIR (a folder with manifest.json)", db_path)
    host = str(cfg.host)
    shown = "127.0.0.1" if host in ANY_ADDRESS else host
    base = f"http://{shown}:{port}"
    invited = store.invite(names, reissue=bool(cfg.reissue)) if names else []
    _report_invitations(invited, base, codes_path)
    exps = ", ".join(f"{e.name} ({e.kind})" for e in store.experiments())
    print(f"lfo review: {db_path} (schema v{store.schema_version()}; {len(store.clips())} clips; "
          f"{len(store.raters())} raters; experiments: {exps})", flush=True)
    if not cfg.serve:
        return 0
    import uvicorn

    from lfo.review.app import create_app

    level = str(cfg.log_level).upper()
    logging.basicConfig(level=level, format="%(asctime)s %(name)s %(message)s", stream=sys.stderr)
    app = create_app(store, experimenter_token=token, hosts=served_hosts(host, cfg.allowed_hosts),
                     body_timeout_s=float(cfg.body_timeout))
    if token is None:
        print(f"lfo review: experimenter token {app.state.experimenter_token} "
              f"(results: {base}/results#token={app.state.experimenter_token})", flush=True)
    print(f"lfo review: open {base}/  (Ctrl+C to stop)", flush=True)
    uvicorn.run(app, host=host, port=port, log_level=level.lower(), access_log=False)
    return 0


def _report_invitations(invited: list[tuple[str, str | None]], base: str, codes_path: Path | None) -> None:
    """Print each new code with its sign-in link (once: only its hash is kept), and write them to ``codes``."""
    import csv
    import io
    from urllib.parse import quote

    new = [(name, code, f"{base}/#name={quote(name)}&code={code}") for name, code in invited if code]
    for name, code, link in new:
        print(f"lfo review: invited {name}: code {code}  {link}", flush=True)
    kept = [name for name, code in invited if not code]
    if kept:
        print(f"lfo review: {len(kept)} raters already had a code (reissue=true gives new ones)", flush=True)
    if codes_path is not None and new:
        from lfo.utils.atomic import atomic_path

        buf = io.StringIO()
        csv.writer(buf).writerows([("name", "code", "link"), *new])
        with atomic_path(codes_path) as tmp:  # mkstemp's 0600 until renamed; kept 0600 after
            tmp.write_text(buf.getvalue(), encoding="utf-8")
            os.chmod(tmp, 0o600)
        os.chmod(codes_path, 0o600)


if __name__ == "__main__":
    raise SystemExit(run_command("review", main))
