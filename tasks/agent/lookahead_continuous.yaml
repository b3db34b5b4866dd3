# Agent option "lookahead_continuous": lfo.agents.make("lookahead_continuous", **params). Its arguments, their types and
# defaults are those of its class (lfo.agents.params_schema("lookahead_continuous")); these are the values it uses.
defaults:
  - lookahead_continuous_schema
  - _self_

params:
  width: 6              # beams kept per level
  candidates: 96        # sampled target poses per beam and level
  max_steps: 10
  min_gain: {default: 0.03, around: 0.003}  # a move must gain this much (lfo.agents.base.MIN_GAIN says why)
  target: 0.98
  patience: 3           # levels without a new best before giving up (around/past need detours)
  settle: 6             # frames of rest after a candidate move before its progress is read (null: pad to the longest)
