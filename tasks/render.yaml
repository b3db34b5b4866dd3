# python -m lfo.render task=<action> n=30 out=clips/ [agent=NAME]: perform, execute in physics, render clips for raters.
# Every setting, its type, default and meaning: lfo/pipeline/config.py (RenderConfig); --help prints them.
defaults:
  - render_schema
  - task: ???
  - agent: lookahead_continuous   # the same default as lfo.train
  - _self_
