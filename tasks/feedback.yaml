# python -m lfo.feedback task=<action> db=review.sqlite: human grades -> a new progress-model version -> new clips -> an A/B experiment.
# Every setting, its type, default and meaning: lfo/pipeline/config.py (FeedbackConfig); --help prints them.
defaults:
  - feedback_schema
  - task: ???
  - agent: greedy_continuous      # the agent that re-performs (tasks/agent/)
  - _self_
