# python -m lfo.tune task=<action> [trials=16 seeds=[0,1,2]]: search the progress model's hyper-parameters
# with Ray Tune (Optuna's TPE + ASHA), scored by the generalisation protocol's held-out figures (docs/tune.md).
# Every setting, its type, default and meaning: lfo/pipeline/config.py (TuneConfig); --help prints them.
defaults:
  - tune_schema
  - task: ???                     # closer | away | next_to | past | around
  - model: lstm                   # the base every trial starts from (tasks/model/, or model=FILE.yaml)
  - _self_
