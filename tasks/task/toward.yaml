# @package task
# Alias of task=closer (formats.md: accept 'toward' wherever a user types an action).
defaults:
  - task_schema
  - _self_

name: closer
action: closer
