# python -m lfo.perform task=<action> configs=FILE out=DIR [agent=NAME] [n=30 seed=0] [reward=model|rules]
defaults:
  - task: ???                  # closer | away | next_to | past | around
  - agent: lookahead_continuous   # tasks/agent/<name>.yaml (the same default as lfo.train)
  - _self_

configs: null        # an lfo.configs/1 file; null = n random layouts from seed
out: ???             # output folder; DIR/trajectories.json is written
n: 30                # random layouts when configs is null
seed: 0
threads: 1           # torch CPU threads (0 = torch's default)
artifacts: null      # default artifacts/<task>/ (its progress/ model is the reward)
reward: model        # model = the learned progress function; rules = lfo.evaluate.rules.RuleProgress
planner: null        # alias of agent (formats.md spells it planner=...)
sim: 2d              # 2d, or 3d: plan in 2-D, then slide each step with the hand in MuJoCo
time_budget: 5.0     # seconds per demonstration
speed: null          # m/s; null = the model's measured speed
