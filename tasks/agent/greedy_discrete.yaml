# Agent option "greedy_discrete" (lfo.agents.make("greedy_discrete", **params)).
name: greedy_discrete
params:
  max_steps: 10
  min_gain: 0.03        # a move must gain this much: smaller gains were moves that undid a performance
  target: 0.98
