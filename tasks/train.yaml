# python -m lfo.train task=<action>: the whole pipeline for one action (pipeline=events: the event slot model).
# Every setting, its type, default and meaning is in the schema, lfo/pipeline/config.py (TrainConfig),
# and the sections it names; `python -m lfo.train task=around --help` prints them composed.
defaults:
  - train_schema
  - task: null                    # closer | away | next_to | past | around (aliases toward, next); required unless pipeline=events
  - model: lstm                   # progress model + classifier settings (tasks/model/)
  - agent: lookahead_continuous   # the default agent (tasks/agent/): best score at < 1 s per demonstration
  - events: cv                    # the events pipeline's settings (tasks/events/)
  - _self_

hydra:
  job:
    chdir: false          # paths in overrides stay relative to where you ran the command
  run:
    dir: artifacts/.runs/${oc.select:task.name,${pipeline}}/${now:%Y%m%d-%H%M%S}
  sweep:
    dir: artifacts/.runs/multirun/${now:%Y%m%d-%H%M%S}
    subdir: ${oc.select:task.name,${pipeline}}-seed${seed}
