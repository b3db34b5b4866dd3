# @package task
# Manner x path event slots on the 15-class recordings (python -m lfo.train task=events data=../shared/data/ecat_learning).
name: events
folds: 5                 # cross-validation folds, split by SESSION (stratified by class file)
split_seeds: 1           # repeat the CV with this many fold shuffles (seed, seed+1, ...)
feature_sets: [qual, quant, both]
decoders: [crf, crf_seq, independent]   # crf = joint MAP over training label combinations per window; crf_seq = + Viterbi over a session's windows; independent = per-slot argmax
progress: true
workers: 0               # processes for the cross-validation (0 = up to 2; results do not depend on it)
hparams:
  encoder: conv          # conv (dilated temporal convolutions) | gru
  hidden: 32
  layers: 1
  dropout: 0.2
  context: 10            # frames of context either side of a window
  steps: 20              # window (+ context) resampled to this many steps
  session_steps: 32      # whole-session stream, resampled (0 = off)
  epochs: 25
  batch: 64
  lr: 0.003
  weight_decay: 0.0001
  aux_weight: 0.5        # per-slot cross-entropy added to the CRF's joint likelihood
  threads: 1
  ensemble: 3            # independently seeded networks, log-probabilities averaged
  pool_ends: true        # also pool the first and last encoder steps (where a stream starts and ends)
