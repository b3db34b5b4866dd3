# Agent option "reinforce_discrete": lfo.agents.make("reinforce_discrete", **params). Its arguments, their types and
# defaults are those of its class (lfo.agents.params_schema("reinforce_discrete")); these are the values it uses.
defaults:
  - reinforce_discrete_schema
  - _self_

params:
  hidden: 64            # MLP width
  lr: 0.003             # Adam learning rate
  gamma: 0.5            # short horizon: see lfo/agents/reinforce.py
  batch: 16             # episodes per update
  max_moves: 10         # moves per episode (TimeLimit)
  train_seconds: 60.0   # training budget when perform finds it untrained
