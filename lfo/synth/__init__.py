"""Synthetic captures: what the project generates instead of recording people.

A scripted performer (:mod:`lfo.synth.performer`) seen by a Kinect-like camera
(:mod:`lfo.synth.kinect`), written as ECAT sessions (:mod:`lfo.synth.ecat_writer`,
:mod:`lfo.synth.sessions`) — or rendered in the MuJoCo scene and read back through cv2.aruco
(:mod:`lfo.synth.rgbd`) — and the embedded default data set (:mod:`lfo.synth.default_data`).
It sits above the readers of :mod:`lfo.capture` (which read what it writes) and the simulators.
"""
