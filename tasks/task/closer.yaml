# @package task
# Slide A closer B: one option of the task group.
defaults:
  - task_schema
  - _self_

name: closer
action: closer
