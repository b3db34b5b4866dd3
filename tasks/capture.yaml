# python -m lfo.capture path=DIR_OR_FILE out=FILE: captured ECAT sessions -> demonstrations (lfo.trajectory/1)
path: ???          # a files.param, a session folder, or a folder searched recursively
out: ???           # trajectories file to write (JSON list), written atomically
margin: 15         # frames kept before and after each annotation span
plot: null         # folder for one top-down PNG per demonstration (null = no plots)
markers: null      # glyph prototypes; null = the nearest markers.json beside/above the sessions
smooth: 3          # moving-average window in frames (0 = no smoothing)
max_speed: 2.0     # m/s; faster single-frame jumps are rejected as flicker
reroute: true      # refill gaps during which a block went round the other one, hidden behind it
hold_next_take: true  # after a span, hold the scene at the take's end once the mover rests and then leaves (the next take)
quiet: false       # no progress bar
