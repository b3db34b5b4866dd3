# python -m lfo.feedback task=<action> db=review.sqlite: human grades -> a new progress model version,
# the agent re-performs the rated layouts with it, the clips are rendered and an A/B experiment
# old vs new is queued in the review database (see docs/review.md).
defaults:
  - task: ???                  # closer | away | next_to | past | around
  - agent: greedy_continuous   # the agent that re-performs (tasks/agent/)
  - _self_

db: review.sqlite    # the review database (python -m lfo.review db=...)
artifacts: null      # default artifacts/<task>/; its progress/ holds the model versions (old ones kept)
grades: null         # optional CSV to import first: rater, clip, grade[, comment][, wrong_step]
positive_above: 7    # mean grade above this -> positive
negative_below: 3    # mean grade below this -> negative
interactive: true    # a rater's "went wrong at step k" mark -> the trajectory from step k on is a negative
version: null        # learn from and re-perform the clips of this model version (null = the most graded one)
out: null            # folder for the new clips (default <artifacts>/clips-<new version>)
epochs: 8            # fine-tuning epochs of the update
lr: 0.001
seed: 0
planner: null        # alias of agent
time_budget: 5.0     # planning seconds per demonstration
sim: 2d              # 3d = execute in MuJoCo physics before rendering; 2d = as planned
view: null           # 3d | topdown; null = the view of the rated clips
inset: true
width: 640
height: 480
per_rater: null      # A/B items per rater (null = all)
