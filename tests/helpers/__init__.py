"""Helpers the tests share: hand-made demonstrations, ECAT fixtures, synthetic event recordings, a QSRLib reference."""
