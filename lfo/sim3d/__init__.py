"""sim3d layer: the MuJoCo table-and-cubes scene (see ../shared/docs/architecture.md, docs/sim3d.md).

Modules: :mod:`~lfo.sim3d.gl` (choose ``MUJOCO_GL`` before MuJoCo loads), :mod:`~lfo.sim3d.scene`
(compose ``assets/mjcf`` with dm_control.mjcf; name-based state access), :mod:`~lfo.sim3d.physics`
(the hand slides a cube in physics), :mod:`~lfo.sim3d.render` (offscreen frames, captions, clips),
:mod:`~lfo.sim3d.fit` (a scene seen from a captured session's camera), :mod:`~lfo.synth.rgbd`
(synthetic RGB-D captures with ArUco detection). Nothing is imported here, so that importing the
package does not load MuJoCo or an OpenGL backend.
"""
