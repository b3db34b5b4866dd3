# Agent option "lookahead_discrete" (lfo.agents.make("lookahead_discrete", **params)).
name: lookahead_discrete
params:
  width: 4
  max_steps: 10
  min_gain: 0.005
  target: 0.98
  patience: 3           # levels without a new best before giving up (around/past need detours)
