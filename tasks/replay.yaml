# python -m lfo.replay path=SESSION annotation=ID out=clip.mp4 [topdown=true]
# Replays one captured demonstration kinematically in the 3-D scene fitted to its session,
# seen from where the Kinect stood.
path: ???            # a session folder or its files.param (ECAT)
annotation: ???      # the annotation id (e.g. a4); a failed lookup lists the session's ids
out: ???             # the MP4 to write (H.264, 30 fps)
topdown: false       # put a top-down view beside the camera view
margin: 15           # frames shown before and after the annotated span
width: 640
height: 480
