# python -m lfo.review clips=DIR db=review.sqlite: the rater web app (see docs/review.md).
# Every setting, its type, default and meaning: lfo/pipeline/config.py (ReviewConfig); --help prints them.
defaults:
  - review_schema
  - _self_
