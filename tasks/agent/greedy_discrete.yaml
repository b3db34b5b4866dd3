# Agent option "greedy_discrete": lfo.agents.make("greedy_discrete", **params). Its arguments, their types and
# defaults are those of its class (lfo.agents.params_schema("greedy_discrete")); these are the values it uses.
defaults:
  - greedy_discrete_schema
  - _self_

params:
  max_steps: 10
  min_gain: {default: 0.03, around: 0.003}  # a move must gain this much (lfo.agents.base.MIN_GAIN says why)
  target: 0.98
  settle: 6             # frames of rest after a candidate move before its progress is read (null: pad to the longest)
