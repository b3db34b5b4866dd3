# python -m lfo.render task=<action> n=30 out=clips/ [agent=NAME] [artifacts=DIR] [reward=model|rules]
# Performs n layouts with an agent (planned in 2-D, executed in MuJoCo physics) and renders
# each as an H.264 MP4 clip (640x480, 30 fps) from the capture's point of view, with the
# sentence as caption and a top-down inset, plus out/manifest.json (lfo.clips/1).
defaults:
  - task: ???                  # closer | away | next_to | past | around
  - agent: lookahead_continuous   # tasks/agent/<name>.yaml (the same default as lfo.train)
  - _self_

out: ???             # the clips folder (created); out/manifest.json lists the clips
n: 30                # random layouts when configs is null
seed: 0
configs: null        # an lfo.configs/1 file instead of random layouts
artifacts: null      # default artifacts/<task>/ (its progress/ model is the reward and the score)
reward: model        # model = the learned progress function; rules = lfo.evaluate.rules.RuleProgress
planner: null        # alias of agent
sim: 3d              # 3d = execute the plan in physics (to = the reached poses); 2d = as planned
view: 3d             # 3d = the Kinect's view; topdown = the table seen from above
inset: true          # top-down inset in the 3-D view
caption: true        # the sentence on the frames; caption=false for the "which sentence" experiment
time_budget: 5.0     # planning seconds per demonstration
speed: null          # m/s; null = the model's measured speed
width: 640
height: 480
