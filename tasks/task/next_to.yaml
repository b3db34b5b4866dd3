# @package task
# Slide A next_to B: one option of the task group.
name: next_to
action: next_to
