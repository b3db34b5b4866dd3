# python -m lfo.classify trajectories=FILE [artifacts=DIR]: which action each trajectory shows.
# Every setting, its type, default and meaning: lfo/pipeline/config.py (ClassifyConfig); --help prints them.
defaults:
  - classify_schema
  - task: null           # optional: read artifacts/<action>/classifier
  - _self_
