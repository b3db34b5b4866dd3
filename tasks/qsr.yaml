# python -m lfo.qsr trajectories=FILE [argd.close=1.2 qtc=0.002]: per-frame QSRLib relations -> lfo.qsr/1.
# Every setting, its type, default and meaning: lfo/pipeline/config.py (QsrConfig); --help prints them.
defaults:
  - qsr_schema
  - _self_
