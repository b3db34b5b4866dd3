"""lfo's Hydra launcher on Ray core: ``python -m lfo.train -m ... hydra/launcher=ray [ray.address=HOST:PORT]``.

Hydra finds launchers in the ``hydra_plugins`` namespace package; the work is in
:mod:`lfo.pipeline.cluster.sweep`. (Hydra's own ``hydra-ray-launcher`` pins cloudpickle < 3 and
an AWS stack, and cannot run a job where the command ran from.)
"""
