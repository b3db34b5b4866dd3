"""Stages of ``python -m lfo.train``: plain functions the entry point calls with typed config parts."""
