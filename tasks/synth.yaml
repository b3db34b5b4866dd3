# python -m lfo.synth out=DIR: synthetic ECAT sessions (scripted performer + Kinect-like camera).
# Every setting, its type, default and meaning: lfo/pipeline/config.py (SynthConfig); --help prints them.
defaults:
  - synth_schema
  - _self_
