"""Training throughput and peak memory of C-DSAC against SB3's SAC, SBX's SAC and sb3-contrib's TQC on
Hopper-v4 and Humanoid-v4.

Usage::

    python bench/bench_cdsac.py [--envs Hopper-v4 Humanoid-v4] [--steps 2000] [--chunk 250]
                                [--learning-starts 1000] [--algos cdsac_closed cdsac_eager sac sbx_sac ...]
                                [--cpu 1] [--out results/bench/cdsac.json]

Each algorithm lives in its own worker process with one thread: ``torch.set_num_threads(1)``, the
OpenMP/MKL thread variables at 1 and, for SBX's JAX, ``XLA_FLAGS=--xla_cpu_multi_thread_eigen=false
intra_op_parallelism_threads=1``; with ``--cpu N`` every worker is pinned to core N (as ``taskset -c N``),
so its peak resident memory (``ru_maxrss``) is its own. A worker first collects ``learning_starts``
uniformly random steps; then the workers take turns, ``chunk`` environment steps (with one gradient
update each) at a time and in rotating order, until each has run ``steps``: only one works at any
moment, and load from other processes on the machine falls on all of them alike. Throughput is env
steps per wall-clock second including the updates; the rate per CPU second of the worker is shown
beside it (a CPU share well below 1 means the machine was busy). The envs run one after the other,
each with its own workers.

All algorithms use the thesis's hyperparameters (Table 3.1: batch 256, buffer 1e6, lr 3e-4, τ 0.005,
γ 0.99; α fixed at 0.2 for Hopper, 0.05 for Humanoid as in Table 3.2): actor (256, 256); critics
(256, 256) for SAC (SB3's and SBX's) and TQC (TQC's defaults otherwise: 2 critics of 25 quantiles, 2
dropped per critic) and (256, 255) for C-DSAC. C-DSAC runs with the kernels a new model gets
(``cdsac_closed``: ``implementation="onednn"`` on a CPU, see :mod:`agents.onednn`) and with PyTorch's
own (``cdsac_eager``, the step of the committed records).
The floor: the same training step written in plain torch, without SB3 (:class:`PlainTorchAgent`): the
same networks (SAC's two (256, 256) critics as one batched product, C-DSAC's (256, 255) Gaussian critics),
the same tanh-Gaussian actor, losses, fused Adam and Polyak update, one env step per update, and a
replay buffer of preallocated tensors; no ``.item()``, no logger, no callbacks, PyTorch's own kernels.
``floor_sac`` and ``floor_cdsac`` run in the same rotation as the others, and every entry is printed as
a fraction of the floor of its own update (C-DSAC's entries of ``floor_cdsac``, SAC's and TQC's of
``floor_sac``).

Goals: issue 19, C-DSAC (closed) at least 1.3x SB3 SAC's rate, or at least 0.9 of its floor, never
below 0.95x SAC; issue 40, C-DSAC (closed) at least SBX SAC's rate on every env. SBX (``sbx-rl``, JAX)
is a bench-only extra, ``pip install -e '.[bench]'``; without it the bench says so and measures the rest.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

ENVS = ("Hopper-v4", "Humanoid-v4")
ENT_COEFS = {"Hopper-v4": 0.2, "Humanoid-v4": 0.05}  # Table 3.2
#: Updates after the random steps and before the measurement (compilation, caches).
WARMUP_UPDATES = 20
SBX_INSTALL = "pip install -e '.[bench]'   (or: pip install 'sbx-rl==0.28.*', torch stays pinned)"
GOAL_RATIO = 1.3
DSACT_GOAL_RATIO = 0.8  # issue: DSAC-T at least 0.8x SAC's steps/s
GOAL_OF_FLOOR = 0.9
MIN_RATIO = 0.95

ALGOS = {
    "cdsac_closed": "C-DSAC (closed)",
    "cdsac_eager": "C-DSAC (closed, eager)",
    "cdsac_grid": "C-DSAC (grid)",
    "sac": "SB3 SAC",
    "sbx_sac": "SBX SAC (JAX)",
    "tqc": "sb3-contrib TQC",
    "sac_cdsac_code": "SAC from C-DSAC code",
    "floor_sac": "floor: plain-torch SAC",
    "floor_cdsac": "floor: plain-torch C-DSAC",
    "dsact": "DSAC-T",  # its own networks: 3 x 256 GELU, policy delay 2 (goal: >= 0.8x SAC)
    "sql": "SQL",  # its own settings: (128, 128), batch 128, 16 + 16 particles
}
DEFAULT_ALGOS = ["cdsac_closed", "cdsac_eager", "cdsac_grid", "sac", "sbx_sac", "tqc", "sac_cdsac_code", "floor_sac",
                 "floor_cdsac", "dsact", "sql"]
#: The floor each entry is read against: the plain-torch version of its own update.
FLOOR_OF = {"cdsac_closed": "floor_cdsac", "cdsac_eager": "floor_cdsac", "cdsac_grid": "floor_cdsac",
            "floor_cdsac": "floor_cdsac", "sac": "floor_sac", "sbx_sac": "floor_sac", "tqc": "floor_sac",
            "sac_cdsac_code": "floor_sac", "floor_sac": "floor_sac"}


def sbx_available() -> bool:
    import importlib.util

    return importlib.util.find_spec("sbx") is not None


class PlainTorchAgent:
    """SAC's or C-DSAC's training step in plain torch, as the floor of what the arithmetic allows.

    One env step with an action from the actor, then one update on a batch of 256: the actor's
    reparameterised tanh-Gaussian sample and log-probability (SB3's, with its 1e-6 in log(1 - tanh²)),
    the clipped double-Q target (the whole distribution of the smaller-mean critic for C-DSAC), the
    critic loss (twice the mean squared error per critic, or the closed-form energy distance), the
    actor loss backpropagated into the actor only, fused Adam and the Polyak update with foreach ops.
    """

    def __init__(self, distributional: bool, learning_starts: int, seed: int, env_id: str):
        import gymnasium as gym
        import torch as th
        from torch import nn

        from agents.cdsac.losses import cramer_gaussian_fast
        from agents.gaussian_critic import StackedLinear

        th.manual_seed(seed)
        self.th, self.loss = th, cramer_gaussian_fast
        self.env = gym.make(env_id)
        self.obs, _ = self.env.reset(seed=seed)
        obs_dim, act_dim = self.env.observation_space.shape[0], self.env.action_space.shape[0]
        self.distributional, self.learning_starts = distributional, learning_starts
        self.gamma, self.tau, self.alpha, self.batch_size = 0.99, 0.005, ENT_COEFS[env_id], 256
        self.latent = nn.Sequential(nn.Linear(obs_dim, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU())
        self.mu, self.log_std = nn.Linear(256, act_dim), nn.Linear(256, act_dim)
        last = 255 if distributional else 256

        def critic() -> nn.Module:
            return nn.Sequential(StackedLinear(2, obs_dim + act_dim, 256), nn.ReLU(), StackedLinear(2, 256, last), nn.ReLU(),
                                 StackedLinear(2, last, 2 if distributional else 1))

        self.critic, self.critic_target = critic(), critic()
        self.critic_target.load_state_dict(self.critic.state_dict())
        self.actor_params = [*self.latent.parameters(), *self.mu.parameters(), *self.log_std.parameters()]
        self.critic_params, self.target_params = list(self.critic.parameters()), list(self.critic_target.parameters())
        self.actor_optimizer = th.optim.Adam(self.actor_params, lr=3e-4, fused=True)
        self.critic_optimizer = th.optim.Adam(self.critic_params, lr=3e-4, fused=True)
        size = 1_000_000
        self.buffer = {"obs": th.zeros(size, obs_dim), "action": th.zeros(size, act_dim), "reward": th.zeros(size, 1),
                       "next_obs": th.zeros(size, obs_dim), "done": th.zeros(size, 1)}
        self.n = 0

    def sample_action(self, obs):
        th = self.th
        latent = self.latent(obs)
        mean, log_std = self.mu(latent), self.log_std(latent).clamp(-20, 2)
        std = log_std.exp()
        gaussian = mean + std * th.randn_like(mean)
        action = th.tanh(gaussian)
        log_prob = (-0.5 * ((gaussian - mean) / std) ** 2 - log_std - 0.5 * math.log(2 * math.pi)).sum(dim=1)
        log_prob = log_prob - th.log(1 - action**2 + 1e-6).sum(dim=1)
        return action, log_prob.reshape(-1, 1)

    def z(self, critic, obs, action):
        out = critic(self.th.cat([obs, action], dim=1)).transpose(0, 1)  # batch x critics x outputs
        if not self.distributional:
            return out
        return self.th.stack((out[..., 0], (0.01 + self.th.nn.functional.softplus(out[..., 1])).clamp(max=1000.0)), dim=2)

    def env_step(self) -> None:
        th = self.th
        if self.n < self.learning_starts:
            action = self.env.action_space.sample()
        else:
            with th.no_grad():
                action = self.sample_action(th.as_tensor(self.obs, dtype=th.float32)[None])[0][0].numpy()
        next_obs, reward, terminated, truncated, _ = self.env.step(action)
        i = self.n % len(self.buffer["obs"])
        for key, value in (("obs", self.obs), ("action", action), ("reward", reward), ("next_obs", next_obs), ("done", terminated)):
            self.buffer[key][i] = th.as_tensor(value, dtype=th.float32)
        self.n += 1
        self.obs = self.env.reset()[0] if terminated or truncated else next_obs

    def update(self) -> None:
        th = self.th
        index = th.randint(0, min(self.n, len(self.buffer["obs"])), (self.batch_size,))
        obs, action, reward, next_obs, done = (self.buffer[k][index] for k in ("obs", "action", "reward", "next_obs", "done"))
        actions_pi, log_prob = self.sample_action(obs)
        with th.no_grad():
            next_actions, next_log_prob = self.sample_action(next_obs)
            next_z = self.z(self.critic_target, next_obs, next_actions)
            smaller = next_z[:, :, :1].argmin(dim=1, keepdim=True)
            next_z = next_z.gather(1, smaller.expand(-1, -1, next_z.shape[2])).squeeze(1)
            target_q = reward + (1 - done) * self.gamma * (next_z[:, :1] - self.alpha * next_log_prob)
            target_sigma = (1 - done) * self.gamma * next_z[:, 1:]
        current_z = self.z(self.critic, obs, action)
        if self.distributional:
            critic_loss = self.loss(current_z[:, :, 0], current_z[:, :, 1], target_q, target_sigma).mean()
        else:
            critic_loss = 2 * 0.5 * th.nn.functional.mse_loss(current_z[:, :, 0], target_q.expand(-1, 2))
        self.critic_optimizer.zero_grad()
        critic_loss.backward()
        self.critic_optimizer.step()
        min_q_pi = self.z(self.critic, obs, actions_pi)[:, :, 0].min(dim=1, keepdim=True).values
        actor_loss = (self.alpha * log_prob - min_q_pi).mean()
        self.actor_optimizer.zero_grad()
        actor_loss.backward(inputs=self.actor_params)
        self.actor_optimizer.step()
        with th.no_grad():
            th._foreach_mul_(self.target_params, 1 - self.tau)
            th._foreach_add_(self.target_params, self.critic_params, alpha=self.tau)

    def learn(self, steps: int, reset_num_timesteps: bool = True) -> None:
        for _ in range(steps):
            self.env_step()
            if self.n > self.learning_starts:
                self.update()

    @property
    def policy(self):
        return self.th.nn.ModuleList([self.latent, self.mu, self.log_std, self.critic, self.critic_target])


def make_model(name: str, learning_starts: int, seed: int, env_id: str):
    """The algorithm ``name`` on ``env_id`` with the shared hyperparameters."""
    import gymnasium as gym

    shared = dict(
        learning_rate=3e-4, buffer_size=1_000_000, learning_starts=learning_starts, batch_size=256, tau=0.005,
        gamma=0.99, train_freq=1, gradient_steps=1, ent_coef=ENT_COEFS[env_id], seed=seed, verbose=0, device="cpu",
    )
    if name in ("floor_sac", "floor_cdsac"):
        return PlainTorchAgent(name == "floor_cdsac", learning_starts, seed, env_id)
    env = gym.make(env_id)
    if name in ("cdsac_closed", "cdsac_eager", "cdsac_grid", "sac_cdsac_code"):
        from agents.cdsac import CDSAC

        options = {"cdsac_closed": {}, "cdsac_eager": {"implementation": "eager"}, "cdsac_grid": {"cramer": "grid"},
                   "sac_cdsac_code": {"distributional": False}}
        return CDSAC("MlpPolicy", env, **options[name], **shared)
    if name == "sac":
        from stable_baselines3 import SAC

        return SAC("MlpPolicy", env, policy_kwargs=dict(net_arch=[256, 256]), **shared)
    if name == "sbx_sac":
        from sbx import SAC as SBXSAC

        return SBXSAC("MlpPolicy", env, policy_kwargs=dict(net_arch=[256, 256]), **{k: v for k, v in shared.items() if k != "device"})
    if name == "tqc":
        from sb3_contrib import TQC

        return TQC("MlpPolicy", env, policy_kwargs=dict(net_arch=[256, 256]), **shared)
    if name == "dsact":
        from agents.dsact import DSACT

        return DSACT("MlpPolicy", env, **shared)
    if name == "sql":
        from agents.sql import SQL

        own = {k: v for k, v in shared.items() if k not in ("ent_coef", "tau", "batch_size")}
        return SQL("MlpPolicy", env, batch_size=128, reward_scale=30.0, **own)
    raise ValueError(f"unknown algorithm {name!r}; known: {', '.join(ALGOS)}")


def parameter_count(model) -> int:
    """Parameters of the policy's networks (targets included): torch modules, or SBX's JAX train states."""
    if not hasattr(model.policy, "qf_state"):
        return sum(p.numel() for p in model.policy.parameters())
    import jax  # SBX: its policy is a torch module without torch parameters

    states = [getattr(model.policy, name) for name in ("actor_state", "qf_state")]
    trees = [tree for state in states for tree in (state.params, getattr(state, "target_params", None)) if tree is not None]
    return sum(leaf.size for tree in trees for leaf in jax.tree_util.tree_leaves(tree))


def worker(name: str, learning_starts: int, seed: int, env_id: str, cpu: int | None) -> None:
    """Serve one algorithm: read a step count per line from stdin, train that many steps, reply in JSON."""
    if cpu is not None:
        os.sched_setaffinity(0, {cpu})
    import torch as th

    th.set_num_threads(1)
    model = make_model(name, learning_starts, seed, env_id)
    model.learn(learning_starts)
    # The first updates, unmeasured: JAX compiles SBX's step at its first call, oneDNN builds its kernels
    wall = time.perf_counter()
    model.learn(WARMUP_UPDATES, reset_num_timesteps=False)
    reply = {"policy_parameters": parameter_count(model), "warmup_s": time.perf_counter() - wall}
    print(json.dumps(reply), flush=True)
    for line in sys.stdin:
        steps = int(line)
        if steps == 0:
            break
        wall, cpu = time.perf_counter(), time.process_time()
        model.learn(steps, reset_num_timesteps=False)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        print(json.dumps({"steps": steps, "wall_s": wall, "cpu_s": cpu}), flush=True)
    print(json.dumps({"peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}), flush=True)


def median_turn_ratio(r: dict, reference: dict) -> float:
    """Median over rounds of r's rate over the reference's: the turns of one round run back to back,
    so they share the machine's load."""
    return statistics.median(
        (s["wall_s"] / s["steps"]) / (c["wall_s"] / c["steps"]) for c, s in zip(r["chunks"], reference["chunks"], strict=True)
    )


class Worker:
    """A worker process and the JSON lines it answers with."""

    def __init__(self, name: str, args: argparse.Namespace, env_id: str):
        self.name = name
        env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", PYTHONWARNINGS="ignore",
                   XLA_FLAGS="--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")
        cmd = [sys.executable, __file__, "--worker", name, "--learning-starts", str(args.learning_starts), "--seed", str(args.seed),
               "--envs", env_id]
        if args.cpu is not None:
            cmd += ["--cpu", str(args.cpu)]
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, env=env, cwd=REPO)

    def ask(self, steps: int) -> dict:
        self.proc.stdin.write(f"{steps}\n")
        self.proc.stdin.flush()
        return self.answer()

    def answer(self) -> dict:
        line = self.proc.stdout.readline()
        if not line:
            self.proc.wait()
            raise RuntimeError(f"benchmark worker {self.name} failed (exit {self.proc.returncode}):\n{self.proc.stderr.read()[-3000:]}")
        return json.loads(line)

    def close(self) -> dict:
        last = self.ask(0)
        self.proc.wait()
        return last


def measure(env_id: str, algos: list[str], args: argparse.Namespace) -> dict[str, dict]:
    """Run the rotation of ``algos`` on ``env_id``; each algorithm's rates, ratios and peak memory."""
    # Start-up and the random warm-up overlap; the measured turns below never do.
    workers = {name: Worker(name, args, env_id) for name in algos}
    results = {name: {"algo": name, "label": ALGOS[name], **w.answer(), "chunks": []} for name, w in workers.items()}
    rounds = -(-args.steps // args.chunk)
    for turn in range(rounds):
        steps = min(args.chunk, args.steps - turn * args.chunk)
        # rotate who goes first, so that no algorithm always follows the same one
        for name in algos[turn % len(algos):] + algos[: turn % len(algos)]:
            results[name]["chunks"].append(workers[name].ask(steps))
        print(f"{env_id}: round {turn + 1}/{rounds} done", flush=True)
    for name, w in workers.items():
        results[name].update(w.close())

    for r in results.values():
        r["steps"] = sum(c["steps"] for c in r["chunks"])
        r["wall_s"] = sum(c["wall_s"] for c in r["chunks"])
        r["cpu_s"] = sum(c["cpu_s"] for c in r["chunks"])
        r["steps_per_s"] = r["steps"] / r["wall_s"]
        r["steps_per_cpu_s"] = r["steps"] / r["cpu_s"]
        r["cpu_share"] = r["cpu_s"] / r["wall_s"]
    sac = results["sac"]
    for r in results.values():
        r["ratio_to_sac"] = r["steps_per_s"] / sac["steps_per_s"]
        r["cpu_ratio_to_sac"] = r["steps_per_cpu_s"] / sac["steps_per_cpu_s"]
        r["median_turn_ratio"] = median_turn_ratio(r, sac)
        floor = results.get(FLOOR_OF.get(r["algo"], ""))  # DSAC-T and SQL have no floor of their own
        if floor is not None:
            r["fraction_of_floor"] = r["steps_per_s"] / floor["steps_per_s"]
            r["median_turn_fraction_of_floor"] = median_turn_ratio(r, floor)
        if "sbx_sac" in results:
            r["median_turn_ratio_to_sbx"] = median_turn_ratio(r, results["sbx_sac"])
    return results


def print_table(env_id: str, algos: list[str], results: dict[str, dict], args: argparse.Namespace) -> None:
    print(f"\n{env_id}: {args.steps} measured steps in turns of {args.chunk} after {args.learning_starts} random steps, "
          f"1 thread{'' if args.cpu is None else f', core {args.cpu}'}\n")
    header = (f"{'algorithm':26s} {'steps/s':>8s} {'x SAC':>6s} {'median turn x':>13s} {'x SBX':>6s} {'of floor':>8s} "
              f"{'median turn':>11s} {'steps/CPU-s':>11s} {'CPU share':>9s} {'peak RSS MiB':>12s} {'params':>8s} {'warm-up s':>9s}")
    print(header)
    print("-" * len(header))
    for name in algos:
        r = results[name]
        of_floor = f"{r['fraction_of_floor']:8.2f} {r['median_turn_fraction_of_floor']:11.2f}" if "fraction_of_floor" in r else f"{'-':>8s} {'-':>11s}"
        of_sbx = f"{r['median_turn_ratio_to_sbx']:6.2f}" if "median_turn_ratio_to_sbx" in r else f"{'-':>6s}"
        print(f"{ALGOS[name]:26s} {r['steps_per_s']:8.1f} {r['ratio_to_sac']:6.2f} {r['median_turn_ratio']:13.2f} {of_sbx} {of_floor} "
              f"{r['steps_per_cpu_s']:11.1f} {r['cpu_share']:9.2f} {r['peak_rss_mib']:12.0f} {r['policy_parameters']:8d} "
              f"{r['warmup_s']:9.1f}")
    print(f"(warm-up: the first {WARMUP_UPDATES} env steps with updates, unmeasured, SBX's JAX compilation included; "
          "x SAC, x SBX: median over rounds of the rate over SB3's / SBX's SAC; of floor: steps/s over the plain-torch "
          "floor of the same update; median turn: the same per round)")


def goals(env_id: str, results: dict[str, dict]) -> dict:
    """Print and return the goal lines of one env."""
    goal: dict = {}
    if "cdsac_closed" in results:
        cdsac = results["cdsac_closed"]
        ratio, of_floor = cdsac["median_turn_ratio"], cdsac.get("median_turn_fraction_of_floor")
        met = ratio >= GOAL_RATIO or (of_floor is not None and of_floor >= GOAL_OF_FLOOR)
        verdict = "met" if met else ("not met, above the minimum" if ratio >= MIN_RATIO else "BELOW THE MINIMUM")
        goal = {"ratio": ratio, "goal": GOAL_RATIO, "fraction_of_floor": of_floor, "goal_of_floor": GOAL_OF_FLOOR,
                "minimum": MIN_RATIO, "met": met, "above_minimum": ratio >= MIN_RATIO}
        floor_text = "no floor measured" if of_floor is None else f"{of_floor:.2f} of its floor"
        print(f"\n{env_id} goal: C-DSAC (closed) >= {GOAL_RATIO}x SAC steps/s or >= {GOAL_OF_FLOOR} of its plain-torch floor "
              f"(minimum {MIN_RATIO}x SAC), median of rounds: {ratio:.2f}x SAC, {floor_text}: {verdict}")
        if "sbx_sac" in results:
            to_sbx = cdsac["median_turn_ratio_to_sbx"]
            cpu_to_sbx = cdsac["steps_per_cpu_s"] / results["sbx_sac"]["steps_per_cpu_s"]  # steadier on a busy machine
            goal.update(ratio_to_sbx=to_sbx, cpu_ratio_to_sbx=cpu_to_sbx, sbx_met=to_sbx >= 1.0)
            eager = results.get("cdsac_eager")
            eager_text = "" if eager is None else f"; eager C-DSAC {eager['median_turn_ratio_to_sbx']:.2f}x SBX SAC"
            print(f"{env_id} goal: C-DSAC (closed) >= SBX SAC steps/s, median of rounds: {to_sbx:.2f}x SBX SAC "
                  f"({cdsac['median_turn_ratio']:.2f}x SB3 SAC, {floor_text}){eager_text}; per CPU second {cpu_to_sbx:.2f}x: "
                  f"{'met' if to_sbx >= 1.0 else 'NOT MET'}")
        if "cdsac_eager" in results:
            goal["speedup_over_eager"] = median_turn_ratio(cdsac, results["cdsac_eager"])
            print(f"{env_id}: C-DSAC (closed) with oneDNN kernels / eager, median of rounds: {goal['speedup_over_eager']:.2f}x")
    if "dsact" in results:
        ratio = results["dsact"]["median_turn_ratio"]
        goal.update(dsact_ratio=ratio, dsact_goal=DSACT_GOAL_RATIO, dsact_met=ratio >= DSACT_GOAL_RATIO)
        print(f"{env_id} goal: DSAC-T >= {DSACT_GOAL_RATIO}x SAC steps/s, median of rounds: {ratio:.2f}x: "
              f"{'met' if ratio >= DSACT_GOAL_RATIO else 'not met'}")
    if "sql" in results:
        print(f"{env_id}: SQL (no goal; its particle sampler costs more per update): {results['sql']['median_turn_ratio']:.2f}x SAC")
    return goal


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--envs", nargs="+", default=list(ENVS), choices=list(ENVS))
    parser.add_argument("--steps", type=int, default=2000, help="measured env steps per algorithm after learning_starts")
    parser.add_argument("--chunk", type=int, default=250, help="env steps per turn of a worker")
    parser.add_argument("--learning-starts", type=int, default=1000, help="random steps before the measurement")
    parser.add_argument("--algos", nargs="+", default=DEFAULT_ALGOS, choices=list(ALGOS))
    parser.add_argument("--cpu", type=int, help="pin every worker to this core (as taskset -c)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=REPO / "results" / "bench" / "cdsac.json")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args()

    if args.worker:
        worker(args.worker, args.learning_starts, args.seed, args.envs[0], args.cpu)
        return

    algos = list(dict.fromkeys(["sac", *args.algos]))  # SAC is the reference of every ratio
    if "sbx_sac" in algos and not sbx_available():
        algos.remove("sbx_sac")
        print(f"SBX is not installed: its SAC is left out (the goal against it cannot be checked). Install it with\n    {SBX_INSTALL}")
    started = time.perf_counter()
    per_env, all_goals = {}, {}
    for env_id in args.envs:
        results = measure(env_id, algos, args)
        print_table(env_id, algos, results, args)
        all_goals[env_id] = goals(env_id, results)
        per_env[env_id] = {"ent_coef": ENT_COEFS[env_id], "results": results}
        if min(r["cpu_share"] for r in results.values()) < 0.9:
            print("note: CPU share below 0.9, the machine was busy; rates are lower than on an idle machine")
    if len(args.envs) > 1 and all("sbx_met" in g for g in all_goals.values()):
        met = all(g["sbx_met"] for g in all_goals.values())
        ratios = ", ".join(f"{env}: {g['ratio_to_sbx']:.2f}x" for env, g in all_goals.items())
        print(f"\ngoal (issue 40): C-DSAC (closed) >= SBX SAC steps/s on {' and '.join(args.envs)} ({ratios}): "
              f"{'met' if met else 'NOT MET'}")

    args.out.parent.mkdir(parents=True, exist_ok=True)
    record = {
        "envs": per_env,
        "steps": args.steps,
        "chunk": args.chunk,
        "learning_starts": args.learning_starts,
        "threads": 1,
        "cpu": args.cpu,
        "machine": {"platform": platform.platform(), "processor": platform.processor(), "cpu_count": os.cpu_count(),
                    "load_average": os.getloadavg()},
        "elapsed_s": time.perf_counter() - started,
        "goal": all_goals,
    }
    args.out.write_text(json.dumps(record, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
