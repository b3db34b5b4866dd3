# python -m lfo.score task=around trajectories=FILE [out=FILE] [artifacts=DIR]: progress -> lfo.scores/1
defaults:
  - task: ???         # action to score: closer | away | next_to | past | around (aliases toward, next)
  - _self_

trajectories: ???     # trajectories file (lfo.trajectory/1 list): captured frames or performed steps
out: null             # output file for lfo.scores/1; null = print it to stdout
artifacts: null       # folder holding progress/ (default artifacts/<action>/; newest v*/ update wins)
model: null           # a progress model folder to use instead of <artifacts>/progress
