# python -m lfo.perform task=<action> configs=FILE out=DIR [agent=NAME] [sim=2d|3d]: perform an action.
# Every setting, its type, default and meaning: lfo/pipeline/config.py (PerformConfig); --help prints them.
defaults:
  - perform_schema
  - task: ???                     # closer | away | next_to | past | around
  - agent: lookahead_continuous   # tasks/agent/<name>.yaml (the same default as lfo.train)
  - _self_
