# @package task
# Slide A past B: one option of the task group.
name: past
action: past
