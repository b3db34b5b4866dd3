# @package model
# Progress model + action classifier (lfo.models); override as model.<key>=value.
hidden: 64              # progress LSTM units; small keeps the agents' batched scoring fast
ensemble: 3             # progress networks per action, trained apart (own negatives, validation split, seed), progress averaged; or {action: n, default: n}
classifier_hidden: 32   # classifier LSTM units (more overfits the ~80 training demonstrations)
classifier_pool: max    # the classifier head also sees the running max of its LSTM outputs (causal): none | max
classifier_label_smoothing: 0.1  # cross-entropy label smoothing of the classifier
classifier_ensemble: 3  # classifier networks trained apart (own seed, validation split, sequences), probabilities averaged
end_weight: 2.0         # loss weight of the completed frames of own-action sequences (where final progress is read)
layers: 1               # stacked LSTM layers
clean_positives: {around: 0.5}  # an action's training demos its own rule grades below this are not its positives (held-out: never)
sweep: [around, past]   # these actions' LSTMs also get the bearing swept round the static block (net sectors, |sum|/8; qual/both)
lr: 0.003               # Adam learning rate
weight_decay: 1.0e-05   # Adam L2 penalty
batch_size: 32          # sequences per mini-batch (length-bucketed)
max_epochs: 60          # upper bound on epochs; early stopping usually ends sooner
patience: 5             # epochs without improvement of the monitored loss that count as the plateau
min_delta: 0.01         # smallest relative loss drop that counts as an improvement
lr_drops: 1             # plateaus that first multiply the learning rate by lr_factor (then stop)
lr_factor: 0.3          # learning-rate factor at such a plateau
monitor: train          # loss that defines the plateau: train (val is too noisy with ~15 demos/action) | val
batches_per_epoch: 20   # an epoch = this many mini-batches of shuffled data (fixed work per epoch)
max_seconds: 110        # wall-clock cap per network (each ensemble member; the issue's 2-minute budget is per network)
grad_clip: 1.0          # gradient norm clip
test_fraction: 0.25     # held-out demonstrations per action (split by demonstration) for metrics
val_fraction: 0.1       # of the remaining ones, held back for the validation curve (logged, not trained on)
rigid: 3                # copies with the whole scene rotated/mirrored/shifted (actions are relations)
scale: 2                # copies with the mover's path scaled about the static block (next to: about its end)
scale_range: [0.5, 1.5] # scale factors drawn from this range
scale_actions: [closer]  # away, next to: no gain measured (next-to separation fell); past, around: people passed and circled 1-3.5 block sizes off B
warps: [0.6, 1.6]       # time-warp factors of own-action copies (faster / slower performers)
sparse: 1               # agent-style sparse-step copies per own-action demonstration
stopped: 2              # "stopped half-way" copies per own-action demonstration (target held at the cut)
stopped_max: 0.6        # latest cut, as a fraction of the span (later cuts look like complete performances)
rest_extra: 60          # every sequence but the stopped copies also rests 0-60 more frames at its end, as those do (else a long rest means "unfinished")
rest_actions: [closer, away, next_to, past]  # the models that get rest_extra; around: same held-out figures, worse agents with it
reversed: auto          # time-reversed copies: auto = negatives, positives for past/around; true/false
wrong_direction: true   # mover's displacement mirrored (moves the opposite way) as negatives
departures: [past]      # these actions' demos from the closest approach on, and turned back there, as negatives
other: true             # the other actions' demonstrations as negatives (target 0)
other_weight: 1.0       # loss weight of those negatives
other_floor: 0.1        # their per-frame weight before their own span (rises to 1 at its end)
none: true              # classifier: idle starts of demonstrations as the "none" class
all_actions: false      # also train the other four progress models (full mean-final-progress matrix)
plots: true             # write out_dir/plots/*.png
