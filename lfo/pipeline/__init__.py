"""What the commands share: the stages of ``lfo.train``, performing, rendering and the feedback
loop as library calls, and where artifacts live.

Entry points (``python -m lfo.<command>``) parse their config and call these; nothing below
this layer imports it.
"""
