# python -m lfo.perform task=<action> configs=FILE out=DIR [agent=NAME] [n=30 seed=0] [reward=model|rules]
defaults:
  - task: ???                  # closer | away | next_to | past | around
  - agent: greedy_continuous   # tasks/agent/<name>.yaml
  - _self_

configs: null        # an lfo.configs/1 file; null = n random layouts from seed
out: ???             # output folder; DIR/trajectories.json is written
n: 30                # random layouts when configs is null
seed: 0
artifacts: null      # default artifacts/<task>/ (its progress/ model is the reward)
reward: model        # model = the learned progress function; rules = lfo.evaluate.rules.RuleProgress
planner: null        # alias of agent (formats.md spells it planner=...)
sim: 2d              # only 2d here; 3d is lfo.sim3d's
time_budget: 5.0     # seconds per demonstration
speed: null          # m/s; null = the model's measured speed
