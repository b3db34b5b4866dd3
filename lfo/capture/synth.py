"""``python -m lfo.capture.synth``: the old name of ``python -m lfo.synth``, kept so scripts keep working.

An entry point only (nothing imports it): synthetic capture lives in :mod:`lfo.synth`, above
the readers of :mod:`lfo.capture`.
"""

if __name__ == "__main__":
    import runpy

    runpy.run_module("lfo.synth", run_name="__main__", alter_sys=True)
