# @package task
# Slide A next_to B: one option of the task group.
defaults:
  - task_schema
  - _self_

name: next_to
action: next_to
