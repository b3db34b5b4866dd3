"""``python -m lfo.tune task=around [trials=16 seeds=[0,1,2]]``: search the progress model's hyper-parameters.

Ray Tune runs ``trials`` configurations of the network's units and layers, the learning rate,
the weight decay and two augmentation counts (:data:`lfo.pipeline.tune.SPACE`), proposed by
Optuna's TPE and stopped early by ASHA, each scored after every split seed by the
generalisation protocol's held-out figures of the task's progress model (in-performer and
synthetic-style "final >= 0.8" and AUC own vs other). The data is what ``lfo.train`` uses
(the embedded synthetic set unless ``data=``); ``model.*`` overrides set the base every trial
starts from (a small ``model.training.max_epochs`` makes a quick search). ``ray.address`` joins
a cluster; null starts a local Ray for the run. Writes ``best.yaml`` (for ``python -m lfo.train
task=around model=best.yaml``), ``trials.json``, ``results.csv`` and ``trials.png`` into ``out``
(default ``artifacts/<task>/tune/``). docs/tune.md has the space, the objective and a measured run.
"""

from __future__ import annotations

from lfo.pipeline.commands import run_command


def main(cfg) -> int:
    from lfo.pipeline.tune import tune_run

    summary = tune_run(cfg)
    best = summary["best"]
    base = next((t for t in summary["trials"] if t["baseline"]), None)
    values = " ".join(f"model.{k}={v}" for k, v in best["config"].items())
    versus = f" (base config: {base['score']:.3f})" if base and base["score"] is not None else ""
    stopped = sum(t["stopped_early"] for t in summary["trials"])
    print(f"best: trial {best['number']} of {len(summary['trials'])}, score {best['score']:.3f}{versus}; "
          f"{stopped} stopped early; {summary['seconds']:.0f} s\n  {values}\n"
          f"-> {summary['out']}/best.yaml (python -m lfo.train task={summary['task']} "
          f"model={summary['out']}/best.yaml), trials.json, results.csv, trials.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(run_command("tune", main))
