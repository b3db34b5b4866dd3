"""Run a function over many argument tuples as Ray tasks: results in order, retries, Ctrl-C.

A worker that dies (killed, out of memory, its node lost) has its task run again up to
``max_retries`` times (:func:`lfo.pipeline.cluster.session.task_options`); an exception raised by
the task itself is not retried, it is raised here as what it was (an ``InputError`` stays one).
Ctrl-C cancels every task still pending or running (their workers are stopped) and re-raises.
"""

from __future__ import annotations

from typing import Callable, Sequence


def run_tasks(fn: Callable, calls: Sequence[tuple], options: dict, desc: str,
              on_result: Callable[[int, object], None] | None = None, progress: bool = True) -> list:
    """``[fn(*args) for args in calls]``, each call a Ray task; ``on_result(i, result)`` as each ends.

    Args:
        fn: a module-level function (workers import it by name).
        calls: the argument tuples; large shared arguments should be ``ray.put`` references.
        options: ``ray.remote(...).options`` keywords (:func:`.session.task_options`).
        desc: the progress bar's label.
    """
    import ray
    from tqdm import tqdm

    remote = ray.remote(fn).options(**options)
    refs = [remote.remote(*args) for args in calls]
    index = {ref: i for i, ref in enumerate(refs)}
    results: list = [None] * len(refs)
    pending = list(refs)
    bar = tqdm(total=len(refs), desc=desc, unit="task", disable=not progress or len(refs) < 2)
    try:
        while pending:  # short waits: Ctrl-C is seen between them, not only once a task ends
            done, pending = ray.wait(pending, num_returns=1, timeout=0.5)
            for ref in done:
                i = index[ref]
                results[i] = ray.get(ref)
                if on_result is not None:
                    on_result(i, results[i])
                bar.update(1)
    except BaseException:  # Ctrl-C or a failed task: nothing of this batch goes on running
        for ref in pending:
            ray.cancel(ref, force=True)
        if pending:  # their workers are gone when this returns
            ray.wait(pending, num_returns=len(pending), timeout=30)
        raise
    finally:
        bar.close()
    return results
