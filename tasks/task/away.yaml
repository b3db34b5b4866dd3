# @package task
# Slide A away B: one option of the task group.
name: away
action: away
