# python -m lfo.replay path=SESSION annotation=ID out=clip.mp4: a captured demonstration replayed in the fitted 3-D scene.
# Every setting, its type, default and meaning: lfo/pipeline/config.py (ReplayConfig); --help prints them.
defaults:
  - replay_schema
  - _self_
