# python -m lfo.train task=<action>: the whole pipeline for one action.
defaults:
  - task: ???            # closer | away | next_to | past | around | events
  - model: lstm          # progress model + classifier hyper-parameters (tasks/model/)
  - agent: lookahead_continuous   # the default agent (tasks/agent/): best score at < 1 s per demonstration
  - _self_

data: null               # null = the embedded synthetic default set; rendered = its MuJoCo RGB-D version; or ECAT sessions
features: qual           # qual | quant | both (qual measured best on the real captures: docs/models.md)
seed: 0
threads: 1               # torch CPU threads (0 = torch's default); small nets run fastest on one
stage: all               # models | agents | all
artifacts: null          # default artifacts/<task>/

hydra:
  job:
    chdir: false          # paths in overrides stay relative to where you ran the command
  run:
    dir: artifacts/.runs/${task.name}/${now:%Y%m%d-%H%M%S}
  sweep:
    dir: artifacts/.runs/multirun/${now:%Y%m%d-%H%M%S}
    subdir: ${task.name}-seed${seed}
