# @package task
# Alias of task=next_to (formats.md: accept 'next' wherever a user types an action).
defaults:
  - task_schema
  - _self_

name: next_to
action: next_to
