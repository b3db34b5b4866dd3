"""Work beyond one process on Ray: sweeps of ``lfo.train``, batch rendering and performing, CV folds.

:mod:`.session` joins a cluster (or starts a local Ray for the run) and says where a task runs;
:mod:`.tasks` maps work over Ray tasks in order, with retries, a progress bar and Ctrl-C;
:mod:`.sweep` runs Hydra sweep jobs as Ray tasks (``hydra/launcher=ray``); :mod:`.batch` splits
``lfo.perform`` and ``lfo.render`` across workers. Ray is imported only when asked for.
docs/cluster.md says how to run on a cluster and what scales how.
"""
