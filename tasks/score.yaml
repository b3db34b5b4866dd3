# python -m lfo.score task=<action> trajectories=FILE [out=FILE]: progress -> lfo.scores/1.
# Every setting, its type, default and meaning: lfo/pipeline/config.py (ScoreConfig); --help prints them.
defaults:
  - score_schema
  - task: ???            # the action to score (aliases toward, next)
  - _self_
