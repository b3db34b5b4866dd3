"""What the policy-gradient agents share: one amortised policy per action, trained on many layouts at once.

A policy sees the scene from the static cube (:mod:`lfo.envs.static_frame`) and picks each move
in that frame, so one network performs on any layout with one forward pass per move. Training:

1. **Warm start** (:mod:`lfo.agents.warm_start`): behavioural cloning of the moves inferred from
   the captured takes of the action (from observation: consecutive poses, no actions recorded).
2. **Policy gradient** in :class:`~lfo.envs.slide2d_vector.Slide2DVectorEnv`: ``batch`` episodes
   in lock-step per update, all their moves scored by the progress model in one call a step. The
   reward is the learned progress gain read after the rest (no rules in it). Advantages are
   normalised, an entropy bonus keeps exploring, and a curriculum widens the layouts from the
   table's middle to its edges over the first ``curriculum`` share of the budget.
   The subclass gives the loss (:mod:`lfo.agents.reinforce`, :mod:`lfo.agents.actor_critic`).

Seeds fix everything (networks, layouts, sampling); a checkpoint (``checkpoint=``) is written as
training goes and a later ``fit`` with the same file resumes from it. Curves go to TensorBoard
(``tb_dir=``) and to :attr:`PolicyAgent.curve`.

torch is imported inside the methods that use it: naming a policy agent must not cost a torch
import before the command has checked its inputs (docs/limits.md).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from tqdm import tqdm

if TYPE_CHECKING:
    import torch

from lfo.agents.base import Agent
from lfo.envs import static_frame as frame
from lfo.utils import atomic
from lfo.utils.errors import InputError

#: What a saved policy's ``.json`` says it is (read back by :func:`load_policy`).
POLICY_FORMAT = "lfo.policy/1"


@dataclass
class Rollout:
    """``T`` moves of ``N`` lock-step episodes (T = the episode length).

    ``alive[t, n]``: episode n had not ended before move t (its move counts). ``u``: the sampled
    moves, unsquashed for the continuous head (``int`` cells for the discrete one). ``mask``: the
    cells the discrete head could pick at each move (None when nothing was masked).
    """

    obs: torch.Tensor  # (T, N, OBS_DIM)
    u: torch.Tensor  # (T, N, 3) or (T, N)
    reward: torch.Tensor  # (T, N)
    alive: torch.Tensor  # (T, N) float 0/1
    final: np.ndarray  # (N,) progress at the end
    mask: torch.Tensor | None = None  # (T, N, cells) bool


class PolicyAgent(Agent):
    """Base of the policy-gradient agents.

    Args:
        discrete: the qualitative grid's cells (categorical head) instead of continuous moves
            (squashed Gaussian head).
        hidden: width of the MLPs.
        lr: Adam learning rate.
        gamma: discount (1: the return is the progress still to gain, which is what is wanted).
        batch: lock-step episodes per update (the vector env's size).
        max_moves: moves per episode.
        entropy: weight of the entropy bonus.
        warm_start: clone the captured takes' moves first (when takes are given to :meth:`fit`).
        clone_steps: Adam steps of that cloning.
        curriculum: share of the budget over which layouts widen from the middle to the edges.
        train_seconds: the budget when none is given.
        seed: seed of the networks, the layouts and the sampling.
        mask_off_table: the discrete head never picks a cell whose slide would leave the table
            (:func:`lfo.envs.static_frame.on_table_cells`), in training and in acting.
    """

    learns = True
    kind = "pg"

    def __init__(self, discrete: bool = False, hidden: int = 64, lr: float = 1e-3, gamma: float = 1.0,
                 batch: int = 64, max_moves: int = 10, entropy: float = 0.003, warm_start: bool = True,
                 clone_steps: int = 400, curriculum: float = 0.3, train_seconds: float = 60.0, seed: int = 0,
                 mask_off_table: bool = True):
        self.discrete = bool(discrete)
        self.mask_off_table = bool(mask_off_table)
        self.hidden, self.lr, self.gamma = int(hidden), float(lr), float(gamma)
        self.batch, self.max_moves = int(batch), int(max_moves)
        self.entropy, self.warm_start, self.clone_steps = float(entropy), bool(warm_start), int(clone_steps)
        self.curriculum, self.train_seconds, self.seed = float(curriculum), float(train_seconds), int(seed)
        if self.batch < 2 or self.max_moves < 1:
            raise InputError(f"batch={batch}, max_moves={max_moves}: expected batch >= 2 and max_moves >= 1")
        self.name = f"{self.kind}-{'discrete' if discrete else 'continuous'}"
        self.policy = self.value = None
        self.curve: list[dict] = []
        self.cloned: dict = {}

    @property
    def masked(self) -> bool:
        """Whether moves are masked: the discrete head with ``mask_off_table`` (a box has no cells)."""
        return self.discrete and self.mask_off_table

    # ------------------------------------------------------------------ networks
    def build(self, block_size: float) -> None:
        import torch

        from lfo.agents.policy_nets import CategoricalPolicy, SquashedGaussianPolicy, mlp

        torch.manual_seed(self.seed)
        _, act = frame.single_spaces(self.discrete, block_size)
        self.policy = CategoricalPolicy(frame.OBS_DIM, act.n, self.hidden) if self.discrete else \
            SquashedGaussianPolicy(frame.OBS_DIM, 3, self.hidden)
        self.value = mlp(frame.OBS_DIM, 1, self.hidden)

    def legal_cells(self, env) -> np.ndarray | None:
        """The cells the discrete head may pick now in ``env`` (vector env or ``StaticFrame``), or
        None where nothing is masked (the continuous head, or ``mask_off_table=False``)."""
        return env.action_masks() if self.masked else None

    def act(self, obs: np.ndarray, sample: bool = False,
            mask: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Moves for a batch of observations: (the env's moves, what the rollout keeps: ``u`` or cells).
        ``mask``: (N, cells) bool, the cells the discrete head may pick (:meth:`legal_cells`)."""
        import torch

        with torch.no_grad():
            o = torch.as_tensor(np.asarray(obs, np.float32))
            m = None if mask is None else torch.as_tensor(np.asarray(mask, bool))
            if not sample:
                a = self.policy.mode(o, m)
                return a.numpy(), a.numpy()
            u = self.policy.sample(o, m)
            return self.policy.squash(u).numpy(), u.numpy()

    # ------------------------------------------------------------------ training
    def make_vector_env(self, model, sim, n: int, autoreset: bool = False, layouts=None):
        from lfo.envs.slide2d_vector import Slide2DVectorEnv

        return Slide2DVectorEnv(n, progress=model, discrete=self.discrete, max_moves=self.max_moves,
                                speed=sim.speed, table=sim.table.extent, block_size=sim.block_size, fps=sim.fps,
                                autoreset=autoreset, layouts=layouts)

    def rollout(self, env, seed: int) -> Rollout:
        """One lock-step batch of episodes, sampling from the policy."""
        import torch

        obs, _ = env.reset(seed=seed)
        keep = {"obs": [], "u": [], "reward": [], "alive": [], "mask": []}
        for _ in range(self.max_moves):
            alive = ~env.done
            if not alive.any():
                break
            mask = self.legal_cells(env)
            moves, u = self.act(obs, sample=True, mask=mask)
            keep["obs"].append(obs)
            keep["u"].append(u)
            if mask is not None:
                keep["mask"].append(mask)
            keep["alive"].append(alive.astype(np.float32))
            obs, reward, _, _, _ = env.step(moves)
            keep["reward"].append(reward.astype(np.float32))
        t = {k: torch.as_tensor(np.stack(v)) for k, v in keep.items() if v}
        return Rollout(t["obs"], t["u"], t["reward"], t["alive"], env.progress.copy(), t.get("mask"))

    def loss(self, ro: Rollout) -> tuple[torch.Tensor, dict]:
        """The policy + value loss of one rollout, and figures to log."""
        raise NotImplementedError(f"{type(self).__name__} must implement loss()")

    def policy_terms(self, ro: Rollout, adv: torch.Tensor) -> tuple[torch.Tensor, dict]:
        """``-mean(log pi * normalised advantage) - entropy * mean(H)`` over the live moves."""
        m = ro.alive.bool()
        a = adv[m]
        a = (a - a.mean()) / (a.std() + 1e-6)
        mask = None if ro.mask is None else ro.mask[m]
        logp = self.policy.log_prob(ro.obs[m], ro.u[m], mask)
        ent = self.policy.entropy(ro.obs[m], mask).mean()
        return -(logp * a).mean() - self.entropy * ent, {"entropy": float(ent.detach())}

    def fit(self, model, sim, seconds: float | None = None, max_updates: int | None = None,
            progress_bar: bool = False, demonstrations=None, tb_dir=None, checkpoint=None) -> list[dict]:
        """Train for ``seconds`` (or ``max_updates``) on ``model``'s reward; return the curve.

        ``demonstrations``: captured takes to warm-start from (those of the model's action are used).
        ``checkpoint``: a file written every few updates; if it exists, training resumes from it.
        The curriculum follows the share of ``max_updates`` done when it is given (so a run is the
        same on any machine), else the share of ``seconds`` spent.
        """
        import torch

        torch.set_num_threads(1)
        budget = float(seconds if seconds is not None else self.train_seconds)
        self.build(sim.block_size)
        opt = torch.optim.Adam([*self.policy.parameters(), *self.value.parameters()], lr=self.lr)
        updates, spent, self.curve = 0, 0.0, []
        ckpt = Path(checkpoint) if checkpoint is not None else None
        if ckpt is not None and ckpt.is_file():
            updates, spent = self._resume(ckpt, opt)
        elif self.warm_start and demonstrations:
            from lfo.agents.warm_start import clone_takes

            self.cloned = clone_takes(self, demonstrations, model, sim)
        env = self.make_vector_env(model, sim, self.batch)
        writer = _writer(tb_dir, self.name)
        t0 = time.perf_counter() - spent
        bar = tqdm(total=round(budget), initial=min(round(spent), round(budget)), desc=self.name, unit="s",
                   disable=not progress_bar, leave=False)
        while time.perf_counter() - t0 < budget and (max_updates is None or updates < max_updates):
            done = updates / max_updates if max_updates else (time.perf_counter() - t0) / budget
            env.spread = min(1.0, done / max(self.curriculum, 1e-9))
            ro = self.rollout(env, seed=self.seed * 1_000_003 + updates)
            loss, logs = self.loss(ro)
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_([*self.policy.parameters(), *self.value.parameters()], 1.0)
            opt.step()
            updates += 1
            row = {"update": updates, "episodes": updates * self.batch,
                   "seconds": round(time.perf_counter() - t0, 3),
                   "return": float((ro.reward * ro.alive).sum(0).mean()),
                   "final_progress": float(np.mean(ro.final)), **logs}
            self.curve.append(row)
            if writer is not None:
                for k, v in row.items():
                    if k not in ("update", "episodes"):
                        writer.add_scalar(f"{self.name}/{k}", v, row["episodes"])
            if ckpt is not None and updates % 10 == 0:
                self._checkpoint(ckpt, opt, updates, row["seconds"])
            bar.n = min(round(time.perf_counter() - t0), bar.total)
            bar.refresh()
        bar.close()
        if writer is not None:
            writer.close()
        if ckpt is not None:
            self._checkpoint(ckpt, opt, updates, round(time.perf_counter() - t0, 3))
        return self.curve

    def _checkpoint(self, path: Path, opt, updates: int, seconds: float) -> None:
        import torch

        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic.atomic_path(path) as tmp:
            torch.save({"policy": self.policy.state_dict(), "value": self.value.state_dict(),
                        "optim": opt.state_dict(), "updates": updates, "seconds": seconds,
                        "curve": self.curve, "cloned": self.cloned, "torch_rng": torch.get_rng_state()}, tmp)

    def _resume(self, path: Path, opt) -> tuple[int, float]:
        import torch

        try:
            ck = torch.load(path, map_location="cpu", weights_only=True)
            self.policy.load_state_dict(ck["policy"])
            self.value.load_state_dict(ck["value"])
            opt.load_state_dict(ck["optim"])
        except Exception as exc:  # a checkpoint of another agent, or a damaged file
            raise InputError(f"cannot resume from this checkpoint: {str(exc).splitlines()[0]}", path) from None
        torch.set_rng_state(ck["torch_rng"])
        self.curve, self.cloned = list(ck["curve"]), dict(ck.get("cloned") or {})
        return int(ck["updates"]), float(ck["seconds"])

    # ------------------------------------------------------------------ performing
    def _ready(self) -> None:
        if self.policy is None:
            raise InputError(f"{self.name}: no trained policy; train it with `python -m lfo.train` (its "
                             f"policies/ folder) or call fit() first")

    def moves(self, obs: np.ndarray, refused, streams: list[np.random.Generator],
              mask: np.ndarray | None = None) -> np.ndarray:
        """How a trained policy acts: its most likely move, except after a refused move, where
        the same scene would ask for the same move again: there a move is drawn from the policy.

        Row ``i`` draws from its own stream ``streams[i]`` (one per layout, :meth:`layout_streams`),
        so a layout is performed the same alone, in any batch, and in 2-D and 3-D wherever the
        poses agree. ``mask``: the cells the discrete head may pick (:meth:`legal_cells`)."""
        import torch

        moves, _ = self.act(obs, mask=mask)
        rows = np.flatnonzero(np.asarray(refused, bool))
        if len(rows):
            noise = torch.as_tensor(np.stack([self.policy.noise(streams[i]) for i in rows]), dtype=torch.float32)
            with torch.no_grad():
                o = torch.as_tensor(np.asarray(obs, np.float32)[rows])
                m = None if mask is None else torch.as_tensor(np.asarray(mask, bool)[rows])
                moves[rows] = self.policy.squash(self.policy.draw(o, noise, m)).numpy()
        return moves

    def layout_streams(self, n: int, first: int = 0) -> list[np.random.Generator]:
        """The draw streams of layouts ``first .. first + n - 1``: seeded by the agent's seed and the index."""
        return [np.random.default_rng([self.seed, first + i]) for i in range(n)]

    def perform(self, layout, model, sim, rng, time_budget=None):
        """Perform one layout (:meth:`perform_many` of one: the vector env of one episode, which is
        ``StaticFrame(Slide2D-v1)`` step for step)."""
        return self.perform_many([layout], model, sim, rng, time_budget)[0]

    def perform_many(self, layouts, model, sim, rng=None, time_budget=None, first: int = 0) -> list:
        """Perform every layout at once in the vector env (one policy pass and one model call a move).

        ``first``: the index of the first layout in the whole set (its draw stream,
        :meth:`layout_streams`), so a set split into parts performs as the whole does.

        An episode ends as in training, at the progress threshold or after ``max_moves`` moves
        (:meth:`moves` says how a move is chosen). Ending it after two refused moves in a row
        instead cost "past" 0.93 -> 0.60 and "around" 0.93 -> 0.87 (REINFORCE, continuous): the
        moves drawn after a refusal are often what gets a performance past B or round it.
        Each demonstration's time is the batch's over its size.
        """
        self._ready()
        t0 = time.perf_counter()
        env = self.make_vector_env(model, sim, len(layouts))
        obs, _ = env.reset(options={"layouts": list(layouts)})
        streams = self.layout_streams(len(layouts), first)
        while not env.done.all():
            obs, _, _, _, _ = env.step(self.moves(obs, env.refused, streams, self.legal_cells(env)))
            if time_budget and time.perf_counter() - t0 > time_budget * len(layouts):
                break
        each = round((time.perf_counter() - t0) / len(layouts), 6)
        return [env.demonstration(i, self.name, seconds=each) for i in range(len(layouts))]

    def perform_in_physics(self, layout, model, table, index: int = 0):
        """Closed loop in ``lfo/Slide3D-v1``: each move chosen from the pose physics reached
        (ended as :meth:`perform_many` ends an episode). The discrete head's mask is read from
        those poses too; ``index`` is the layout's index in its set, for its draw stream. Moves
        whose corridor meets the other cube are refused as in 2-D (``refuse_contact``): pushed into
        B by the hand, the policies trained in 2-D knocked it askew (next to, continuous: 0.70 and
        0.60 in 3-D against 0.88 and 0.98 in 2-D)."""
        from lfo.envs.slide3d_v1 import Slide3DEnv

        self._ready()
        t0 = time.perf_counter()
        env = frame.StaticFrame(Slide3DEnv(progress=model, discrete=self.discrete, speed=getattr(model, "speed", None),
                                           table=table.extent, block_size=table.block_size, refuse_contact=True),
                                self.max_moves)
        try:
            obs, _ = env.reset(options={"layout": layout})
            streams, done = self.layout_streams(1, index), False
            while not done:
                mask = self.legal_cells(env)
                move = self.moves(obs[None], [obs[-1] > 0.5], streams, None if mask is None else mask[None])
                obs, _, term, trunc, _ = env.step(move[0])
                done = term or trunc
            return env.unwrapped.demonstration(self.name, seconds=round(time.perf_counter() - t0, 4))
        finally:
            env.close()

    def state_dict(self) -> dict:
        """Policy and value weights (for ``torch.save``; load with ``weights_only=True``)."""
        return {"policy": self.policy.state_dict(), "value": self.value.state_dict()}


def _writer(tb_dir, name: str):
    if tb_dir is None:
        return None
    from torch.utils.tensorboard import SummaryWriter

    return SummaryWriter(str(Path(tb_dir) / name))


def load_policy(agent: PolicyAgent, path, sim) -> PolicyAgent:
    """Load weights saved by :func:`save_policy` into ``agent`` (its networks built to fit)."""
    import torch

    from lfo.utils.weights_file import check_weights_file

    check_weights_file(path)  # a mapping of finite tensors (a truncated or NaN file refused here)
    agent.build(sim.block_size)
    try:
        sd = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many types for a truncated or corrupt file
        text = str(exc).strip()
        raise InputError(f"unreadable policy: {text.splitlines()[0] if text else type(exc).__name__}", path) from None
    if not (isinstance(sd, dict) and isinstance(sd.get("policy"), dict) and isinstance(sd.get("value"), dict)):
        raise InputError("not a saved policy (expected the policy's and value's weights)", path)
    try:
        agent.policy.load_state_dict(sd["policy"])
        agent.value.load_state_dict(sd["value"])
    except RuntimeError as exc:
        raise InputError(f"policy does not fit the agent: {str(exc).splitlines()[0]}", path) from None
    return agent


def load_saved_policy(agent_name: str, path: Path, params: dict, sim) -> PolicyAgent:
    """The agent ``agent_name`` rebuilt as it was saved (its ``.json`` shape over ``params``) with its weights.

    The saved seed (of the moves drawn after a refused move) is kept unless ``params`` names one,
    so a reloaded policy acts as the one that was saved."""
    from lfo import agents as registry

    meta = {}
    info = Path(path).with_suffix(".json")
    if info.is_file():
        from lfo.core.limits import read_json

        meta = read_json(info)
        if not isinstance(meta, dict) or meta.get("format", POLICY_FORMAT) != POLICY_FORMAT:
            raise InputError(f"not a saved policy's description (expected format {POLICY_FORMAT})", info)
    shape = {k: meta[k] for k in ("hidden", "max_moves") if isinstance(meta.get(k), int) and 1 <= meta[k] <= 4096}
    if meta:  # as saved; a .json without the key predates the mask: trained, and so acting, without it
        shape["mask_off_table"] = meta.get("mask_off_table") is True
    saved_seed = {"seed": meta["seed"]} if isinstance(meta.get("seed"), int) else {}  # draws after a refusal
    agent = registry.make(agent_name, **{**saved_seed, **dict(params), **shape})
    return load_policy(agent, path, sim)


def save_policy(agent: PolicyAgent, folder: Path, name: str) -> None:
    """``folder/<name>.pt`` (the policy's and value's state dicts) beside ``<name>.json`` (its shape), atomically."""
    import torch

    folder.mkdir(parents=True, exist_ok=True)
    with atomic.atomic_path(folder / f"{name}.pt") as tmp:
        torch.save(agent.state_dict(), tmp)
    atomic.write_json(folder / f"{name}.json", {
        "format": POLICY_FORMAT, "agent": name, "discrete": agent.discrete, "hidden": agent.hidden,
        "max_moves": agent.max_moves, "mask_off_table": agent.masked, "seed": agent.seed,
        "observation": f"lfo.envs.static_frame ({frame.OBS_DIM})", "reach_block_sizes": frame.REACH,
        "updates": len(agent.curve), "cloned": agent.cloned})
