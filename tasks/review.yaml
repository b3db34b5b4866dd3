# python -m lfo.review clips=DIR db=review.sqlite: the rater web app (see docs/review.md).
clips: null          # folder with manifest.json (lfo.clips/1) or the manifest file; null = serve what the db holds
db: review.sqlite    # the SQLite database (created and migrated on start; never wiped)
host: 127.0.0.1      # 0.0.0.0 to let raters on the lab network connect
port: 8000
per_rater: null      # items per rater per experiment (null = every item)
seed: 0              # seeds the per-rater queue shuffles
log_level: info      # request log level (info logs every request)
