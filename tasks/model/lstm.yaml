# The progress models and the classifier. Every setting's default, type and meaning is in
# lfo/models/config.py (ModelConfig: network, training, augmentation, classifier sections).
# An experiment is another file here, e.g. tasks/model/wide.yaml:
#   defaults: [lstm_schema, _self_]
#   network: {hidden: 128}
# used as `python -m lfo.train task=around model=wide`.
defaults:
  - lstm_schema
  - _self_
