# @package task
# Slide A away B: one option of the task group.
defaults:
  - task_schema
  - _self_

name: away
action: away
