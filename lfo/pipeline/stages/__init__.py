"""Stages of ``python -m lfo.train``: plain functions the entry point calls with typed config parts.

They orchestrate only: the models, agents and measurements they call live in the layers below.
"""
