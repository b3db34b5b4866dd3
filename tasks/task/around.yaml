# @package task
# Slide A around B: one option of the task group.
defaults:
  - task_schema
  - _self_

name: around
action: around
