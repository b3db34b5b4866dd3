"""Physical constants of the capture set-up, kept in one place (the original let them drift)."""

#: Side of the real cube: 6 inches, in metres.
BLOCK_SIZE: float = 0.1524
#: Side of the real table top: 5 feet, in metres.
TABLE_SIDE: float = 1.524
#: Default table extent ``[xmin, ymin, xmax, ymax]`` in the table frame (centred, metres).
TABLE_EXTENT: tuple[float, float, float, float] = (-TABLE_SIDE / 2, -TABLE_SIDE / 2, TABLE_SIDE / 2, TABLE_SIDE / 2)
#: Kinect v2 capture rate, frames per second.
FPS: int = 30
#: Default sliding speed (m/s) for turning agent steps into frames when no measured speed is
#: given; ``lfo.train`` measures the performers' median speed from the captures and uses that.
DEFAULT_SPEED: float = 0.25
#: Side of the printed glyph square on each cube face, metres: the median edge length of all
#: 3-D glyph corners in the six real sessions (44.8 k faces, IQR 0.084-0.091; docs/capture.md).
GLYPH_SIDE: float = 0.0878
