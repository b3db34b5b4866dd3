# python -m lfo.events path=DIR_OR_FILE out=FILE: slot labels of every labelled window (JSON list).
# Every setting, its type, default and meaning: lfo/pipeline/config.py (EventsCommandConfig); --help prints them.
defaults:
  - events_schema
  - _self_
