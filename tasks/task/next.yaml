# @package task
# Alias of task=next_to (formats.md: accept 'next' wherever a user types an action).
name: next_to
action: next_to
