# @package task
# Slide A past B: one option of the task group.
defaults:
  - task_schema
  - _self_

name: past
action: past
