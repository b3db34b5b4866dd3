# python -m lfo.synth out=DIR: synthetic ECAT sessions (scripted performer + Kinect-like camera).
out: null          # folder to write <Action>/Session<k>/files.param (+ truth.json) into; required
n: 20              # performances per action (sessions of at most 20)
seed: 0
mode: geometric    # geometric (camera model) | rendered (needs lfo.synth.rgbd.render_session)
overwrite: false   # replace an existing synthetic set at out
