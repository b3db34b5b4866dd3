# The events pipeline (python -m lfo.train pipeline=events data=../shared/data/ecat_learning):
# cross-validation by session of the manner x path slot model. Every setting's default, type and
# meaning is in lfo/pipeline/stages/events.py (EventsConfig) and lfo/models/events.py (EventHParams).
defaults:
  - cv_schema
  - _self_
