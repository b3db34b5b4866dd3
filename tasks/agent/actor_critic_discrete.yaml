# Agent option "actor_critic_discrete": lfo.agents.make("actor_critic_discrete", **params). Its arguments, their types and
# defaults are those of its class (lfo.agents.params_schema("actor_critic_discrete")); these are the values it uses.
defaults:
  - actor_critic_discrete_schema
  - _self_

params:
  hidden: 64            # MLP width
  lr: 0.003             # Adam learning rate
  gamma: 0.99
  batch: 16             # episodes per update
  max_moves: 10         # moves per episode (TimeLimit)
  train_seconds: 60.0   # training budget when perform finds it untrained
