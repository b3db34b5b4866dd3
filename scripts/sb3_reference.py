"""Stable-Baselines3 references on the policies' own env, reward and budget: PPO (both heads), SAC.

Each trains on :class:`lfo.agents.sb3_env.SB3VecEnv` around the same vectorised
``lfo/Slide2DStatic-v1`` (64 envs, 10 moves, the learned progress gain read after the rest as the
reward) for ``--seconds`` of wall time, then performs the 30 unseen evaluation layouts of
``lfo.train``'s agents stage with its deterministic policy, graded by the project's evaluator.
No warm start (SB3 has none); everything else is SB3's defaults except the rollout length (one
episode per env per PPO update).

    .venv/bin/python scripts/sb3_reference.py --models /tmp/real --seconds 180 --out bench/sb3
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from lfo.agents.sb3_env import SB3VecEnv
from lfo.envs.slide2d_vector import Slide2DVectorEnv
from lfo.evaluate import report as reports
from lfo.models.progress import ProgressModel
from lfo.pipeline.stages.agents import EVAL_SEED
from lfo.sim2d import Sim2D, Table, random_layouts
from lfo.utils import atomic

ACTIONS = ["closer", "away", "next_to", "past", "around"]
RUNS = {"ppo_continuous": ("PPO", False), "ppo_discrete": ("PPO", True), "sac_continuous": ("SAC", False)}


def _env(model, sim, discrete: bool, n: int, autoreset: bool, seed: int = 0):
    return Slide2DVectorEnv(n, progress=model, discrete=discrete, max_moves=10, speed=sim.speed,
                            table=sim.table.extent, block_size=sim.block_size, autoreset=autoreset)


def run(action: str, key: str, model, sim, layouts, seconds: float, seed: int) -> dict:
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.callbacks import BaseCallback

    algo, discrete = RUNS[key]

    class Budget(BaseCallback):
        def _on_training_start(self) -> None:
            self.t0 = time.perf_counter()

        def _on_step(self) -> bool:
            return time.perf_counter() - self.t0 < seconds

    venv = SB3VecEnv(_env(model, sim, discrete, 64, True))
    venv.seed(seed)
    if algo == "PPO":
        learner = PPO("MlpPolicy", venv, n_steps=10, batch_size=64, seed=seed, verbose=0, device="cpu")
    else:
        learner = SAC("MlpPolicy", venv, seed=seed, verbose=0, device="cpu", learning_starts=640)
    t0 = time.perf_counter()
    learner.learn(total_timesteps=10**9, callback=Budget())
    train_s = time.perf_counter() - t0
    env = _env(model, sim, discrete, len(layouts), False)
    obs, _ = env.reset(options={"layouts": list(layouts)})
    t0 = time.perf_counter()
    while not env.done.all():
        act, _ = learner.predict(obs, deterministic=True)
        obs, *_ = env.step(act)
    act_ms = (time.perf_counter() - t0) / len(layouts) * 1e3
    demos = [env.demonstration(i, f"sb3-{key}") for i in range(len(layouts))]
    figures, _, _ = reports.measure(demos, model, action)
    return {"action": action, "agent": f"sb3_{key}", "train_seconds": round(train_s, 1),
            "timesteps": int(learner.num_timesteps), "evaluator": round(float(figures["evaluator"]), 3),
            "progress": round(float(figures["progress"]), 3), "act_ms_batched": round(act_ms, 2)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", required=True, type=Path)
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--actions", nargs="+", default=ACTIONS)
    ap.add_argument("--runs", nargs="+", default=list(RUNS))
    ap.add_argument("--seconds", type=float, default=180.0)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    import torch

    torch.set_num_threads(1)
    rows = []
    for action in args.actions:
        model = ProgressModel.load(args.models / action / "progress")
        sim = Sim2D(Table(block_size=model.block_size), speed=model.speed)
        layouts = random_layouts(30, EVAL_SEED + args.seed, sim.table)
        for key in args.runs:
            row = run(action, key, model, sim, layouts, args.seconds, args.seed)
            print(json.dumps(row), flush=True)
            rows.append(row)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic.write_json(args.out / "sb3.json", {"seconds": args.seconds, "seed": args.seed, "rows": rows})
    print("mean evaluator by run:", {k: round(float(np.mean([r["evaluator"] for r in rows if r["agent"] == f"sb3_{k}"])), 3)
                                     for k in args.runs})


if __name__ == "__main__":
    main()
