# Agent option "lookahead_discrete" (lfo.agents.make("lookahead_discrete", **params)).
name: lookahead_discrete
params:
  width: 4
  max_steps: 10
  min_gain: 0.03        # a move must gain this much: smaller gains were moves that undid a performance
  target: 0.98
  patience: 3           # levels without a new best before giving up (around/past need detours)
