# Agent option "greedy_continuous": lfo.agents.make("greedy_continuous", **params). Its arguments, their types and
# defaults are those of its class (lfo.agents.params_schema("greedy_continuous")); these are the values it uses.
defaults:
  - greedy_continuous_schema
  - _self_

params:
  candidates: 128       # sampled target poses scored per move
  max_steps: 10         # most moves per demonstration
  min_gain: {default: 0.03, around: 0.003}  # a move must gain this much (lfo.agents.base.MIN_GAIN says why)
  target: 0.98          # stop once progress reaches this
  patience: 1           # moves without a new best before giving up (docs/agents.md: 1 beat 2 and 0)
  settle: 6             # frames of rest after a candidate move before its progress is read (null: pad to the longest)
