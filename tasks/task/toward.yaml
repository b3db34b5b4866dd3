# @package task
# Alias of task=closer (formats.md: accept 'toward' wherever a user types an action).
name: closer
action: closer
