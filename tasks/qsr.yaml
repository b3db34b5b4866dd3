# python -m lfo.qsr trajectories=FILE: per-frame qualitative relations (lfo.qsr/1, a JSON list).
trajectories: null       # a lfo.trajectory/1 file (JSON list or one object); relative to your cwd
out: null                # null = print to stdout; else write the JSON list to this file (atomically)
argd:                    # qualitative distance: label -> threshold in block sizes (d <= threshold)
  close: 1.5
  near: 3.0
  far: 6.0
mos: 0.005               # moving-or-static threshold, metres per frame
qtc: 0.005               # QTC_C quantisation factor, metres per frame
