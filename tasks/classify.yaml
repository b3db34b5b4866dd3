# python -m lfo.classify trajectories=FILE [artifacts=DIR]: which action each trajectory shows
defaults:
  - task: null        # optional: read artifacts/<action>/classifier (default: newest artifacts/*/classifier)
  - _self_

trajectories: ???     # trajectories file (lfo.trajectory/1 list): captured frames or performed steps
artifacts: null       # folder holding classifier/ (overrides task)
model: null           # a classifier folder to use instead
out: null             # output JSON file; null = print to stdout
