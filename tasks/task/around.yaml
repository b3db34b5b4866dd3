# @package task
# Slide A around B: one option of the task group.
name: around
action: around
