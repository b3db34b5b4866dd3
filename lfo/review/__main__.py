"""``python -m lfo.review clips=DIR db=review.sqlite [host=127.0.0.1 port=8000]``: serve the rater app.

Opens (creates, migrates) the database, registers the manifest's clips and the default
experiments (grade, which sentence, and A/B where clips of two model versions share a
layout), prints the URL and serves until interrupted. Restarting never wipes answers.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

from lfo.pipeline.commands import run_command
from lfo.utils.errors import InputError


def main(cfg) -> int:
    """Run the server described by ``cfg`` (see ``tasks/review.yaml``)."""
    import uvicorn

    from lfo.review.app import create_app
    from lfo.review.store import Store

    db_path = Path(str(cfg.db)).expanduser().resolve()
    store = Store(db_path, seed=int(cfg.seed))
    if cfg.clips is not None:
        ids = store.add_manifest(Path(str(cfg.clips)).expanduser().resolve())
        store.ensure_default_experiments(ids, per_rater=None if cfg.per_rater is None else int(cfg.per_rater))
    elif not store.experiments():
        raise InputError("the database has no experiments yet: give clips=DIR (a folder with manifest.json)", db_path)
    port = int(cfg.port)
    if not 0 <= port < 65536:
        raise InputError(f"port {port} is not 0..65535")
    level = str(cfg.log_level).upper()
    logging.basicConfig(level=level, format="%(asctime)s %(name)s %(message)s", stream=sys.stderr)
    exps = ", ".join(f"{e.name} ({e.kind})" for e in store.experiments())
    host = str(cfg.host)
    shown = "127.0.0.1" if host in ("0.0.0.0", "::") else host
    print(f"lfo review: {db_path} (schema v{store.schema_version()}; {len(store.clips())} clips; experiments: {exps})",
          flush=True)
    print(f"lfo review: open http://{shown}:{port}/  (Ctrl+C to stop)", flush=True)
    uvicorn.run(create_app(store), host=host, port=port, log_level=level.lower(), access_log=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(run_command("review", main))
