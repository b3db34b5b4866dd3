# Agent option "greedy_discrete" (lfo.agents.make("greedy_discrete", **params)).
name: greedy_discrete
params:
  max_steps: 10
  min_gain: 0.005
  target: 0.98
