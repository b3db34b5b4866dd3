# python -m lfo.capture path=DIR_OR_FILE out=FILE: captured ECAT sessions -> demonstrations (lfo.trajectory/1).
# Every setting, its type, default and meaning: lfo/pipeline/config.py (CaptureConfig); --help prints them.
defaults:
  - capture_schema
  - _self_
