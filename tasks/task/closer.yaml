# @package task
# Slide A closer B: one option of the task group.
name: closer
action: closer
