#!/usr/bin/python3
"""A plain-PyTorch peer of guidedrl's LAC, SAC and TD3 updates, and a side-by-side benchmark.

The peer builds the same networks (widths, activations, torch-default U(±1/√fan_in) init), the same
Adam optimisers and learning rates, the same losses and update order as
algorithms/lac/lac_autograd.cpp, algorithms/sac/sac_autograd.cpp (see ../shared/spec/algorithms.md)
and algorithms/td3/td3_agent.cpp, written as ordinary PyTorch: nn.Sequential/nn.Module, torch.no_grad
for targets, autograd for the scalar duals, no torch.compile/jit. Like `guidedrl bench update` it
uses one thread, observation_dim 16 and action_dim 1, a replay buffer of 2000 random transitions
(actions from the agent's exploration policy), the agent's batch (sampled inside the timed update),
warmup then N timed updates (upper median, as the C++ takes it), and 20 x 1000 batch-1 stochastic
action calls (median per call, numpy float32 in, numpy out). It also times the deterministic action
and the 256^3 GEMM rate (same method as the C++ bench). Both sides start from the same OpenBLAS,
pinned by the environment to its AVX2 kernels; the C++ passes use their own AVX-512 product where
the CPU has it, else their AVX2 one (cpp_gemm_kernel; GUIDEDRL_GEMM=blas in the environment puts
them on OpenBLAS too).

Some details follow the C++ rather than the shortest Python, so that both sides do the same matrix
products: LAC's actor step runs the actor once on [s; s'] (the critic runs twice there on either
side: without a graph on (s, a), frozen on (s', ã')). TD3's actor step backpropagates through an
unfrozen Q1, whose weight gradients the next critic step clears, and its q statistic runs both
critics. One timed TD3 update is one update() call, critic step every time, actor and Polyak step
every policy_delay-th time, so its median covers both kinds.

usage:
  /usr/bin/python3 scripts/bench_peer.py [--agent lac|sac|td3] [--updates 40] [--warmup 5]
      one timing run of the Python peer, JSON on stdout
  /usr/bin/python3 scripts/bench_peer.py --check
      fixed-seed losses of the first updates and the spec's sanity properties, JSON
  /usr/bin/python3 scripts/bench_peer.py --compare --guidedrl build/guidedrl [--rounds 3]
      [--updates 40] [--agents lac,sac] [--cpp-backend auto|autograd|fused]
      interleaved fresh processes (C++, Python, C++, Python, ...), median per side, JSON with
      update_ratio and action_ratio = Python time / C++ time per agent (--agents: any of
      lac,sac,td3; --cpp-backend picks the C++ update, auto by default); --tuned-malloc gives the Python processes the glibc malloc thresholds
      guidedrl's main sets with mallopt (without them most of the LAC update gap is
      mmap/munmap churn of the [512, 256] activations)
"""
import argparse
import copy
import hashlib
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import torch
from torch import nn

# The defaults of LacOptions::defaults() (lac_base.cpp), OffPolicyOptions (SAC v2) and
# Td3Options::td3_defaults() (td3_agent.h).
CONFIGS = {
    "lac": dict(
        actor_widths=[256, 256, 256], critic_widths=[256, 256, 256], activation=nn.LeakyReLU,
        log_std_min=-10.0, log_std_max=1.0, batch_size=256, gamma=0.999, tau=5e-3,
        lr_actor=1e-4, lr_critic=3e-4, lr_decay_steps=10_000_000, entropy_weight=2.0,
        alpha3=0.995, lambda_=1.0, with_replacement=False, terminal_at_time_limit=True),
    "sac": dict(
        actor_widths=[256, 256], critic_widths=[256, 256], activation=nn.ReLU,
        log_std_min=-20.0, log_std_max=2.0, batch_size=256, gamma=0.99, tau=5e-3,
        lr_actor=3e-4, lr_critic=3e-4, lr_decay_steps=0, entropy_weight=1.0,
        with_replacement=True, terminal_at_time_limit=False),
    "td3": dict(
        actor_widths=[256, 256], critic_widths=[256, 256], activation=nn.ReLU, batch_size=256,
        gamma=0.99, tau=5e-3, lr_actor=3e-4, lr_critic=3e-4, lr_decay_steps=0,
        exploration_noise=0.1, target_noise=0.2, target_noise_clip=0.5, policy_delay=2,
        with_replacement=True, terminal_at_time_limit=False),
}
ACTION_DIM = 1
TRANSITIONS = 2000  # max(4 · batch, 2000), as bench_update_command.cpp
EPISODE_STEPS = 1000  # bench update marks every 1000th transition as truncated
HALF_LOG_TWO_PI = 0.5 * math.log(2.0 * math.pi)
# The glibc thresholds experiments/main.cpp sets with mallopt, as environment variables.
TUNED_MALLOC = {"MALLOC_MMAP_THRESHOLD_": str(64 << 20), "MALLOC_TRIM_THRESHOLD_": str(256 << 20),
                "MALLOC_TOP_PAD_": str(16 << 20)}


# ---------------------------------------------------------------------------------------------
# Networks


def mlp(sizes, activation, output_dim=0):
    """Linear + activation per hidden width, then an optional linear output layer."""
    layers = []
    for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
        layers += [nn.Linear(fan_in, fan_out), activation()]
    if output_dim:
        layers.append(nn.Linear(sizes[-1], output_dim))
    return nn.Sequential(*layers)


def tanh_log_det(u):
    """log(1 - tanh² u) = 2 (log 2 - u - softplus(-2u)), stable for any u."""
    return 2.0 * (math.log(2.0) - u - nn.functional.softplus(-2.0 * u))


def squashed_gaussian_log_prob(u, mean, log_std):
    z = (u - mean) * torch.exp(-log_std)
    log_normal = -0.5 * z.square() - log_std - HALF_LOG_TWO_PI
    return (log_normal - tanh_log_det(u)).sum(-1)


class SquashedGaussianActor(nn.Module):
    def __init__(self, obs_dim, act_dim, widths, activation, log_std_min, log_std_max):
        super().__init__()
        self.net = mlp([obs_dim] + widths, activation, 2 * act_dim)
        self.log_std_min, self.log_std_max = log_std_min, log_std_max

    def forward(self, obs):
        mean, log_std = self.net(obs).chunk(2, dim=-1)
        return mean, log_std.clamp(self.log_std_min, self.log_std_max)

    def sample(self, obs):
        mean, log_std = self(obs)
        u = mean + log_std.exp() * torch.randn_like(mean)
        return torch.tanh(u), squashed_gaussian_log_prob(u, mean, log_std)


class TanhActor(nn.Module):
    """μ(s) = tanh(net(s)), in [-1, 1]^A."""

    def __init__(self, obs_dim, act_dim, widths, activation):
        super().__init__()
        self.net = mlp([obs_dim] + widths, activation, act_dim)

    def forward(self, obs):
        return torch.tanh(self.net(obs))


class LyapunovCritic(nn.Module):
    """L(s, a) = Σ_j h_j², h the activated last hidden layer: [B]."""

    def __init__(self, obs_dim, act_dim, widths, activation):
        super().__init__()
        self.net = mlp([obs_dim + act_dim] + widths, activation)

    def forward(self, obs, act):
        return self.net(torch.cat([obs, act], -1)).square().sum(-1)


class TwinQCritic(nn.Module):
    def __init__(self, obs_dim, act_dim, widths, activation):
        super().__init__()
        self.q1 = mlp([obs_dim + act_dim] + widths, activation, 1)
        self.q2 = mlp([obs_dim + act_dim] + widths, activation, 1)

    def forward(self, obs, act):
        x = torch.cat([obs, act], -1)
        return self.q1(x).squeeze(-1), self.q2(x).squeeze(-1)


def set_requires_grad(module, flag):
    for p in module.parameters():
        p.requires_grad_(flag)


def make_target(module):
    target = copy.deepcopy(module)
    set_requires_grad(target, False)
    return target


@torch.no_grad()
def polyak_update(target, source, tau):
    for t, s in zip(target.parameters(), source.parameters()):
        t.lerp_(s, tau)


def set_lr(optimizer, lr):
    for group in optimizer.param_groups:
        group["lr"] = lr


def lyapunov_target(cost, done, next_lyapunov, gamma):
    return cost + gamma * (1.0 - done) * next_lyapunov


def clipped_q_target(reward, done, next_q1, next_q2, gamma):
    return reward + gamma * (1.0 - done) * torch.min(next_q1, next_q2)


def smoothed_target_action(target_action, noise, target_noise, target_noise_clip):
    """ā' = clip(μ̄(s') + clip(σ̃ ε, -c, c), -1, 1): TD3's target policy smoothing."""
    smoothing = (target_noise * noise).clamp(-target_noise_clip, target_noise_clip)
    return (target_action + smoothing).clamp(-1.0, 1.0)


def soft_q_target(reward, done, next_q1, next_q2, next_log_prob, entropy_weight, gamma):
    return reward + gamma * (1.0 - done) * (torch.min(next_q1, next_q2)
                                            - entropy_weight * next_log_prob)


# ---------------------------------------------------------------------------------------------
# Replay buffer and agents


class ReplayBuffer:
    def __init__(self, capacity, obs_dim, act_dim):
        self.obs = torch.zeros(capacity, obs_dim)
        self.act = torch.zeros(capacity, act_dim)
        self.reward = torch.zeros(capacity)
        self.cost = torch.zeros(capacity)
        self.next_obs = torch.zeros(capacity, obs_dim)
        self.done = torch.zeros(capacity)
        self.size = 0

    def add_batch(self, obs, act, reward, cost, next_obs, done):
        n = obs.shape[0]
        rows = slice(self.size, self.size + n)
        self.obs[rows], self.act[rows], self.next_obs[rows] = obs, act, next_obs
        self.reward[rows], self.cost[rows], self.done[rows] = reward, cost, done
        self.size += n

    def sample(self, batch_size, with_replacement):
        if with_replacement:
            idx = torch.randint(self.size, (batch_size,))
        else:
            idx = torch.randperm(self.size)[:batch_size]
        return (self.obs[idx], self.act[idx], self.reward[idx], self.cost[idx],
                self.next_obs[idx], self.done[idx])


class OffPolicyAgent:
    """The replay buffer and the learning-rate decay; a subclass builds actor, critic and their
    optimisers actor_opt and critic_opt."""

    def __init__(self, cfg, obs_dim, act_dim):
        self.cfg = cfg
        self.act_dim = act_dim
        self.replay = ReplayBuffer(TRANSITIONS, obs_dim, act_dim)
        self.observed_steps = 0

    def lr_factor(self):
        steps = self.cfg["lr_decay_steps"]
        return 1.0 if steps == 0 else max(0.0, 1.0 - self.observed_steps / steps)

    def apply_lr_decay(self):
        factor = self.lr_factor()
        if self.cfg["lr_decay_steps"]:
            set_lr(self.actor_opt, self.cfg["lr_actor"] * factor)
            set_lr(self.critic_opt, self.cfg["lr_critic"] * factor)
        return factor

    def sample_batch(self):
        return self.replay.sample(self.cfg["batch_size"], self.cfg["with_replacement"])


class MaxEntropyAgent(OffPolicyAgent):
    """A squashed-Gaussian actor and the learned entropy weight β_H, as LAC and SAC share."""

    def __init__(self, cfg, obs_dim, act_dim):
        super().__init__(cfg, obs_dim, act_dim)
        self.actor = SquashedGaussianActor(obs_dim, act_dim, cfg["actor_widths"], cfg["activation"],
                                           cfg["log_std_min"], cfg["log_std_max"])
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=cfg["lr_actor"])
        self.log_beta = torch.tensor(math.log(cfg["entropy_weight"]), requires_grad=True)
        self.beta_opt = torch.optim.Adam([self.log_beta], lr=cfg["lr_actor"])
        self.target_entropy = -float(act_dim)

    def apply_lr_decay(self):
        factor = super().apply_lr_decay()
        if self.cfg["lr_decay_steps"]:
            set_lr(self.beta_opt, self.cfg["lr_actor"] * factor)
        return factor

    def exploration_actions(self, obs):
        """Actions of the stochastic policy for a batch of observations, no graph."""
        with torch.no_grad():
            return self.actor.sample(obs)[0]

    def update_entropy_weight(self, log_prob):
        loss = -(self.log_beta * (log_prob.detach() + self.target_entropy)).mean()
        self.beta_opt.zero_grad()
        loss.backward()
        self.beta_opt.step()
        return loss.item()

    def act(self, obs, deterministic=False):
        """Batch-1 action from a float32 numpy observation, as OffPolicyAgent::act."""
        with torch.no_grad():
            mean, log_std = self.actor(torch.as_tensor(obs).unsqueeze(0))
            if deterministic:
                action = torch.tanh(mean)
            else:
                action = torch.tanh(mean + log_std.exp() * torch.randn_like(mean))
            return action[0].numpy()


class LacAgent(MaxEntropyAgent):
    def __init__(self, cfg, obs_dim, act_dim):
        super().__init__(cfg, obs_dim, act_dim)
        self.critic = LyapunovCritic(obs_dim, act_dim, cfg["critic_widths"], cfg["activation"])
        self.target_critic = make_target(self.critic)
        self.target_actor = make_target(self.actor)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=cfg["lr_critic"])
        self.log_lambda = torch.tensor(math.log(cfg["lambda_"]), requires_grad=True)
        self.lambda_opt = torch.optim.Adam([self.log_lambda], lr=cfg["lr_actor"])

    def update(self):
        c = self.cfg
        set_lr(self.lambda_opt, c["lr_actor"] * self.apply_lr_decay())
        s, a, _, cost, s2, done = self.sample_batch()
        n = s.shape[0]

        # 1. Critic target: a'' ~ π_θ'(s'), y = c + γ (1 - d) L_φ'(s', a'').
        with torch.no_grad():
            a2, _ = self.target_actor.sample(s2)
            target = lyapunov_target(cost, done, self.target_critic(s2, a2), c["gamma"])

        # 2. J_L = mean((L_φ(s, a) - y)²).
        lyapunov = self.critic(s, a)
        critic_loss = (lyapunov - target).square().mean()
        self.critic_opt.zero_grad()
        critic_loss.backward()
        self.critic_opt.step()

        # 3. Δ = mean(L(s', ã') - sg(L(s, a)) + α3 c); J_π = sg(λ) Δ + sg(β_H) mean(log π(ã|s)).
        lam = min(max(self.log_lambda.exp().item(), 0.0), 1.0)
        beta = self.log_beta.exp().item()
        actions, log_probs = self.actor.sample(torch.cat([s, s2]))
        log_prob = log_probs[:n]
        with torch.no_grad():
            lyapunov_now = self.critic(s, a)  # sg(L(s, a)) after the critic step: no graph
        set_requires_grad(self.critic, False)
        delta = (self.critic(s2, actions[n:]) - lyapunov_now + c["alpha3"] * cost).mean()
        actor_loss = lam * delta + beta * log_prob.mean()
        self.actor_opt.zero_grad()
        actor_loss.backward()
        self.actor_opt.step()
        set_requires_grad(self.critic, True)

        # 4. J_β = -mean(log β_H · sg(log π + H̄)).
        entropy_weight_loss = self.update_entropy_weight(log_prob)
        # 5. J_λ = -log λ · sg(Δ).
        lambda_loss = -self.log_lambda * delta.detach()
        self.lambda_opt.zero_grad()
        lambda_loss.backward()
        self.lambda_opt.step()
        # 6. Targets.
        polyak_update(self.target_actor, self.actor, c["tau"])
        polyak_update(self.target_critic, self.critic, c["tau"])

        return {"critic_loss": critic_loss.item(), "actor_loss": actor_loss.item(),
                "lyapunov": lyapunov.mean().item(), "lyapunov_decrease": delta.item(),
                "entropy": -log_prob.mean().item(),
                "lambda": min(max(self.log_lambda.exp().item(), 0.0), 1.0),
                "lambda_loss": lambda_loss.item(), "entropy_weight": self.log_beta.exp().item(),
                "entropy_weight_loss": entropy_weight_loss}


class SacAgent(MaxEntropyAgent):
    def __init__(self, cfg, obs_dim, act_dim):
        super().__init__(cfg, obs_dim, act_dim)
        self.critic = TwinQCritic(obs_dim, act_dim, cfg["critic_widths"], cfg["activation"])
        self.target_critic = make_target(self.critic)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=cfg["lr_critic"])

    def update(self):
        c = self.cfg
        self.apply_lr_decay()
        s, a, reward, _, s2, done = self.sample_batch()
        beta = self.log_beta.exp().item()

        # 1. y = r + γ (1 - d) (min_j Q̄_j(s', a') - β_H log π(a'|s')), a' ~ π_θ(s').
        with torch.no_grad():
            a2, log_prob2 = self.actor.sample(s2)
            q1_next, q2_next = self.target_critic(s2, a2)
            target = soft_q_target(reward, done, q1_next, q2_next, log_prob2, beta, c["gamma"])

        # 2. Σ_j mean((Q_j(s, a) - y)²), one optimiser.
        q1, q2 = self.critic(s, a)
        critic_loss = (q1 - target).square().mean() + (q2 - target).square().mean()
        self.critic_opt.zero_grad()
        critic_loss.backward()
        self.critic_opt.step()

        # 3. mean(sg(β_H) log π(ã|s) - min_j Q_j(s, ã)), critics frozen.
        action, log_prob = self.actor.sample(s)
        set_requires_grad(self.critic, False)
        q = torch.min(*self.critic(s, action))
        actor_loss = (beta * log_prob - q).mean()
        self.actor_opt.zero_grad()
        actor_loss.backward()
        self.actor_opt.step()
        set_requires_grad(self.critic, True)

        # 4. Entropy weight; 5. Polyak on the critics.
        entropy_weight_loss = self.update_entropy_weight(log_prob)
        polyak_update(self.target_critic, self.critic, c["tau"])

        return {"critic_loss": critic_loss.item(), "actor_loss": actor_loss.item(),
                "q": q.mean().item(), "entropy": -log_prob.mean().item(),
                "entropy_weight": self.log_beta.exp().item(),
                "entropy_weight_loss": entropy_weight_loss}


class Td3Agent(OffPolicyAgent):
    def __init__(self, cfg, obs_dim, act_dim):
        super().__init__(cfg, obs_dim, act_dim)
        self.actor = TanhActor(obs_dim, act_dim, cfg["actor_widths"], cfg["activation"])
        self.target_actor = make_target(self.actor)
        self.critic = TwinQCritic(obs_dim, act_dim, cfg["critic_widths"], cfg["activation"])
        self.target_critic = make_target(self.critic)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=cfg["lr_actor"])
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=cfg["lr_critic"])
        self.updates = 0

    def explore(self, action):
        noise = self.cfg["exploration_noise"] * torch.randn_like(action)
        return (action + noise).clamp(-1.0, 1.0)

    def exploration_actions(self, obs):
        with torch.no_grad():
            return self.explore(self.actor(obs))

    def act(self, obs, deterministic=False):
        """Batch-1 action from a float32 numpy observation, as Td3Agent::act."""
        with torch.no_grad():
            action = self.actor(torch.as_tensor(obs).unsqueeze(0))[0]
            return (action if deterministic else self.explore(action)).numpy()

    def update(self):
        c = self.cfg
        self.apply_lr_decay()
        s, a, reward, _, s2, done = self.sample_batch()
        noise = torch.randn(s.shape[0], self.act_dim)

        # 1. y = r + γ (1 - d) min_j Q̄_j(s', ā'), ā' the smoothed target action.
        with torch.no_grad():
            a2 = smoothed_target_action(self.target_actor(s2), noise, c["target_noise"],
                                        c["target_noise_clip"])
            target = clipped_q_target(reward, done, *self.target_critic(s2, a2), c["gamma"])

        # 2. Σ_j mean((Q_j(s, a) - y)²), one optimiser.
        q1, q2 = self.critic(s, a)
        critic_loss = (q1 - target).square().mean() + (q2 - target).square().mean()
        self.critic_opt.zero_grad()
        critic_loss.backward()
        self.critic_opt.step()
        # q: mean Q1(s, a) of the loss's own forward pass, before the step, as in the C++.
        stats = {"critic_loss": critic_loss.item(), "q": q1.mean().item()}

        # 3. Every policy_delay-th update: -mean Q1(s, μ(s)) on the actor, then Polyak on both
        #    targets. Q1 is not frozen: its gradients are cleared by the next critic step.
        self.updates += 1
        if self.updates % c["policy_delay"] == 0:
            actor_loss = -self.critic.q1(torch.cat([s, self.actor(s)], -1)).squeeze(-1).mean()
            self.actor_opt.zero_grad()
            actor_loss.backward()
            self.actor_opt.step()
            stats["actor_loss"] = actor_loss.item()
            polyak_update(self.target_actor, self.actor, c["tau"])
            polyak_update(self.target_critic, self.critic, c["tau"])
        return stats


AGENTS = {"lac": LacAgent, "sac": SacAgent, "td3": Td3Agent}


def build_agent(name, obs_dim, seed):
    torch.manual_seed(seed)
    cfg = CONFIGS[name]
    agent = AGENTS[name](cfg, obs_dim, ACTION_DIM)
    # Random transitions as bench update: s, s' ~ N(0, I), a from the exploration policy,
    # c = mean |s|, r = -c, done at every 1000th step when the time limit is terminal.
    obs, next_obs = torch.randn(TRANSITIONS, obs_dim), torch.randn(TRANSITIONS, obs_dim)
    action = agent.exploration_actions(obs)
    cost = obs.abs().mean(-1)
    truncated = (torch.arange(TRANSITIONS) % EPISODE_STEPS == EPISODE_STEPS - 1).float()
    done = truncated if cfg["terminal_at_time_limit"] else torch.zeros(TRANSITIONS)
    agent.replay.add_batch(obs, action, -cost, cost, next_obs, done)
    agent.observed_steps = TRANSITIONS
    return agent


# ---------------------------------------------------------------------------------------------
# Timing (one process)


def median(values):
    """values[n // 2] of the sorted values, as the C++ bench's median: for TD3's mix of critic-only
    and delayed updates the mean of the two middle values would fall between the two kinds."""
    return statistics.median_high(values)


def gemm_gflops():
    a, b, c = torch.randn(256, 256), torch.randn(256, 256), torch.empty(256, 256)
    for _ in range(20):
        torch.mm(a, b, out=c)
    seconds = []
    for _ in range(30):
        start = time.perf_counter()
        for _ in range(20):
            torch.mm(a, b, out=c)
        seconds.append((time.perf_counter() - start) / 20)
    return 2.0 * 256 ** 3 / median(seconds) / 1e9


def time_actions(agent, obs, deterministic):
    per_call = []
    for _ in range(20):
        start = time.perf_counter()
        for _ in range(1000):
            agent.act(obs, deterministic)
        per_call.append(1e6 * (time.perf_counter() - start) / 1000)
    return median(per_call)


def bench(name, obs_dim, updates, warmup, seed):
    agent = build_agent(name, obs_dim, seed)
    for _ in range(warmup):
        agent.update()
    update_ms = []
    for _ in range(updates):
        start = time.perf_counter()
        agent.update()
        update_ms.append(1e3 * (time.perf_counter() - start))
    obs = np.random.default_rng(seed).standard_normal(obs_dim).astype(np.float32)
    cfg = CONFIGS[name]
    return {"agent": name, "implementation": "python", "batch_size": cfg["batch_size"],
            "actor_widths": cfg["actor_widths"], "critic_widths": cfg["critic_widths"],
            "observation_dim": obs_dim, "updates": updates, "warmup": warmup,
            "update_ms": median(update_ms), "update_ms_min": min(update_ms),
            "action_us": time_actions(agent, obs, deterministic=False),
            "action_deterministic_us": time_actions(agent, obs, deterministic=True),
            "gemm_gflops": gemm_gflops(), "threads": torch.get_num_threads(),
            "torch": torch.__version__, "python": platform.python_version()}


# ---------------------------------------------------------------------------------------------
# Fixed-seed losses and the spec's sanity properties


def snapshot(module):
    return [p.detach().clone() for p in module.parameters()]


def all_changed(before, module):
    return all(not torch.equal(b, p) for b, p in zip(before, module.parameters()))


def check(name, obs_dim, seed, steps=3):
    runs = []
    for _ in range(2):  # twice, for bit-identical losses under a fixed seed
        agent = build_agent(name, obs_dim, seed)
        actor, critic = snapshot(agent.actor), snapshot(agent.critic)
        runs.append([agent.update() for _ in range(steps)])
        if not all_changed(actor, agent.actor) or not all_changed(critic, agent.critic):
            raise SystemExit(f"bench_peer --check: {name}: a parameter did not move")
    agent = build_agent(name, obs_dim, seed)
    s = agent.replay.obs[:agent.cfg["batch_size"]]
    if name == "td3":
        return dict({"seed": seed, "updates": runs[0], "bit_identical_rerun": runs[0] == runs[1],
                     "every_actor_and_critic_parameter_moved": True},
                    **check_td3_properties(agent, obs_dim, seed, s))
    with torch.no_grad():
        a, log_prob = agent.actor.sample(s)
        values = agent.critic(s, a)
        values = values if name == "lac" else torch.min(*values)
    result = {
        "seed": seed, "updates": runs[0], "bit_identical_rerun": runs[0] == runs[1],
        "every_actor_and_critic_parameter_moved": True,
        "shapes": {"log_prob": list(log_prob.shape), "critic": list(values.shape),
                   "action": list(a.shape)},
        "initial_critic_mean": values.mean().item(),
        "initial_entropy": -log_prob.mean().item(),
    }
    if name == "lac":
        result["lyapunov_nonnegative"] = bool((values >= 0).all())
        result["lambda_in_unit_interval"] = all(0.0 <= u["lambda"] <= 1.0 for u in runs[0])
    else:
        y = soft_q_target(torch.zeros(1), torch.zeros(1), torch.ones(1), torch.full((1,), 2.0),
                          torch.full((1,), -1.0), 0.5, 0.9)
        result["stub_soft_target_1_35"] = abs(y.item() - 1.35) < 1e-6
    return result


def check_td3_properties(agent, obs_dim, seed, s):
    """TD3's properties on a fresh agent: the delayed actor and target steps, Polyak τ on them, the
    smoothed target action and the clipped double-Q target, actions in [-1, 1]."""
    c = agent.cfg
    with torch.no_grad():
        a = agent.actor(s)
        values = torch.min(*agent.critic(s, a))

    def unchanged(before, module):
        return all(torch.equal(b, p) for b, p in zip(before, module.parameters()))

    def polyak_exact(old_target, module, target):
        return all(torch.equal(o.lerp(p, c["tau"]), q) for o, p, q in
                   zip(old_target, module.parameters(), target.parameters()))

    actor, critic = snapshot(agent.actor), snapshot(agent.critic)
    target_actor, target_critic = snapshot(agent.target_actor), snapshot(agent.target_critic)
    stats = [agent.update()]  # update 1: the critic step only (policy_delay 2)
    first = {
        "critic_moved_on_non_delayed_update": all_changed(critic, agent.critic),
        "actor_unchanged_on_non_delayed_update": unchanged(actor, agent.actor),
        "targets_unchanged_on_non_delayed_update": (unchanged(target_actor, agent.target_actor)
                                                    and unchanged(target_critic,
                                                                  agent.target_critic)),
    }
    actor = snapshot(agent.actor)
    stats.append(agent.update())  # update 2: critic, actor, then Polyak on both targets
    second = {
        "actor_moved_on_delayed_update": all_changed(actor, agent.actor),
        "targets_polyak_tau_on_delayed_update": (
            polyak_exact(target_actor, agent.actor, agent.target_actor)
            and polyak_exact(target_critic, agent.critic, agent.target_critic)),
    }
    stats += [agent.update() for _ in range(2)]
    delayed = [(i + 1) % c["policy_delay"] == 0 for i in range(len(stats))]

    # A large observation saturates tanh, so that the noise has to be clamped.
    obs = 100.0 * np.random.default_rng(seed).standard_normal(obs_dim).astype(np.float32)
    stochastic = np.stack([agent.act(obs) for _ in range(1000)])
    with torch.no_grad():
        mu = agent.actor(torch.as_tensor(obs).unsqueeze(0))[0].numpy()
    stub_action = smoothed_target_action(torch.tensor([0.9, -0.9, 0.0]),
                                         torch.tensor([5.0, -5.0, 1.0]), 0.2, 0.5)
    stub_y = clipped_q_target(torch.zeros(2), torch.tensor([0.0, 1.0]), torch.ones(2),
                              torch.full((2,), 2.0), 0.9)
    return dict(
        shapes={"critic": list(values.shape), "action": list(a.shape)},
        initial_critic_mean=values.mean().item(),
        losses_finite=all(math.isfinite(v) for u in stats for v in u.values()),
        actor_loss_only_on_delayed_updates=all(("actor_loss" in u) == d
                                               for u, d in zip(stats, delayed)),
        **first, **second,
        actions_in_unit_interval=bool(np.all(np.abs(stochastic) <= 1.0)),
        stochastic_actions_vary=bool(np.unique(stochastic).size > 1),
        deterministic_action_is_tanh_mu=bool(np.array_equal(agent.act(obs, True), mu)),
        stub_smoothed_target_action_1_m1_0_2=bool(torch.allclose(
            stub_action, torch.tensor([1.0, -1.0, 0.2]))),
        stub_clipped_double_q_target_0_9_0=bool(torch.allclose(stub_y,
                                                               torch.tensor([0.9, 0.0]))),
    )


def check_all(obs_dim, seed):
    u = torch.tensor([0.0, 1.0, -1.0, 5.0, -5.0, 20.0, -20.0])
    expected = torch.tensor([0.0, -0.86756166, -0.86756166, -8.61379644, -8.61379644,
                             -38.61370564, -38.61370564])
    log_det = tanh_log_det(u)
    u64 = torch.linspace(-8, 8, 1601, dtype=torch.float64)
    identity = (tanh_log_det(u64) - torch.log(1 - torch.tanh(u64) ** 2)).abs().max().item()
    return {"tanh_log_det": {"fp32_values": log_det.tolist(),
                             "matches_spec": bool(torch.allclose(log_det, expected, atol=1e-5)),
                             "fp64_identity_max_error_abs_u_le_8": identity},
            "lac": check("lac", obs_dim, seed), "sac": check("sac", obs_dim, seed),
            "td3": check("td3", obs_dim, seed)}


# ---------------------------------------------------------------------------------------------
# Side-by-side comparison


def run_json(cmd, env=None):
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    if proc.returncode != 0:
        raise SystemExit(f"bench_peer: {' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr}")
    text = proc.stdout
    start = text.find("{")
    if start < 0:
        raise SystemExit(f"bench_peer: no JSON in the output of {' '.join(cmd)}:\n{text}")
    return json.JSONDecoder().raw_decode(text[start:])[0]


def cpp_setting(report, key):
    """batch_size, actor_widths or critic_widths of a C++ bench report: from its agent_config
    (every default filled in), or top-level where a binary reports them there."""
    if report.get(key) is not None:
        return report[key]
    config = report.get("agent_config") or {}
    if key == "batch_size":
        value = config.get(key)
    else:  # actor_widths, critic_widths: the "widths" of the "actor" or "critic" block
        value = (config.get(key[:-len("_widths")]) or {}).get("widths")
    # The config reader stores integers it filled in as JSON numbers, possibly 256.0.
    if isinstance(value, list):
        return [int(v) if float(v).is_integer() else v for v in value]
    return int(value) if isinstance(value, float) and value.is_integer() else value


def read_first(path, prefix):
    try:
        with open(path) as f:
            for line in f:
                if line.startswith(prefix):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


def package_version(name):
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", name], stdout=subprocess.PIPE,
                             stderr=subprocess.DEVNULL, text=True)
        return out.stdout.strip() or None
    except OSError:
        return None


def machine_info(binary):
    cores = set()
    physical = core = None
    with open("/proc/cpuinfo") as f:
        for line in f:
            key, _, value = line.partition(":")
            key = key.strip()
            if key == "physical id":
                physical = value.strip()
            elif key == "core id":
                core = value.strip()
                cores.add((physical, core))
    with open(binary, "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()
    blas = "/etc/alternatives/libblas.so.3-x86_64-linux-gnu"
    return {
        "cpu": read_first("/proc/cpuinfo", "model name"),
        "logical_cpus": os.cpu_count(), "physical_cores": len(cores) or None,
        "kernel": platform.release(), "python": platform.python_version(),
        "python_torch": torch.__version__,
        "packages": {p: package_version(p) for p in ("libtorch1.13", "python3-torch",
                                                     "libopenblas0-openmp")},
        "libblas": os.path.realpath(blas) if os.path.exists(blas) else None,
        "openblas_env": {k: v for k, v in os.environ.items() if k.startswith("OPENBLAS")
                         or k.startswith("OMP_")},
        "guidedrl_gemm_env": os.environ.get("GUIDEDRL_GEMM"),
        "guidedrl": os.path.abspath(binary), "guidedrl_sha256": digest,
        "threads_per_process": 1, "loadavg_start": list(os.getloadavg()),
    }


def compare(args):
    if not args.guidedrl or not os.access(args.guidedrl, os.X_OK):
        raise SystemExit("bench_peer --compare: --guidedrl PATH must name the guidedrl binary")
    machine = machine_info(args.guidedrl)
    # One copy for every round, so that a rebuild during the benchmark cannot mix binaries.
    workdir = tempfile.mkdtemp(prefix="bench_peer_")
    binary = os.path.join(workdir, "guidedrl")
    shutil.copy2(args.guidedrl, binary)
    agents = args.agents.split(",")
    common = ["--observation-dim", str(args.observation_dim), "--updates", str(args.updates),
              "--warmup", str(args.warmup)]
    samples = {a: {"cpp": [], "python": []} for a in agents}
    python_env = dict(os.environ, **(TUNED_MALLOC if args.tuned_malloc else {}))
    try:
        for r in range(args.rounds):
            for name in agents:
                backend = ["--set", f"agent.backend={args.cpp_backend}"]
                cpp = run_json([binary, "bench", "update", "--agent", name] + common + backend)
                py = run_json([sys.executable, os.path.abspath(__file__), "--agent", name,
                               "--seed", str(args.seed + r)] + common, env=python_env)
                for key in ("batch_size", "actor_widths", "critic_widths", "observation_dim"):
                    if cpp_setting(cpp, key) != py.get(key):
                        raise SystemExit(f"bench_peer: {name}: {key} differs: C++ "
                                         f"{cpp_setting(cpp, key)}, Python {py.get(key)} "
                                         f"(update CONFIGS to match)")
                samples[name]["cpp"].append(cpp)
                samples[name]["python"].append(py)
                print(f"round {r + 1}/{args.rounds} {name}: C++ {cpp['update_ms']:.2f} ms "
                      f"{cpp['action_us']:.1f} us, Python {py['update_ms']:.2f} ms "
                      f"{py['action_us']:.1f} us", file=sys.stderr)
    finally:
        shutil.rmtree(workdir, ignore_errors=True)

    machine["loadavg_end"] = list(os.getloadavg())
    report = {"machine": machine, "cpp_backend": args.cpp_backend,
              "rounds": args.rounds, "updates": args.updates,
              "warmup": args.warmup, "observation_dim": args.observation_dim,
              "python_malloc": TUNED_MALLOC if args.tuned_malloc else "glibc defaults"}
    for name in agents:
        cpp, py = samples[name]["cpp"], samples[name]["python"]

        def med(runs, key):
            return statistics.median(run[key] for run in runs)

        entry = {
            "cpp_update_ms": med(cpp, "update_ms"), "python_update_ms": med(py, "update_ms"),
            "cpp_action_us": med(cpp, "action_us"), "python_action_us": med(py, "action_us"),
        }
        entry["update_ratio"] = entry["python_update_ms"] / entry["cpp_update_ms"]
        entry["action_ratio"] = entry["python_action_us"] / entry["cpp_action_us"]
        entry["python_action_deterministic_us"] = med(py, "action_deterministic_us")
        entry["cpp_backend"] = cpp[0].get("backend")
        entry["cpp_gemm_kernel"] = cpp[0].get("gemm_kernel")
        entry["cpp_gemm_gflops"] = med(cpp, "gemm_gflops")
        entry["python_gemm_gflops"] = med(py, "gemm_gflops")
        entry["gflop_per_update"] = cpp[0].get("gflop_per_update")  # null where not counted
        for key in ("batch_size", "actor_widths", "critic_widths"):
            entry[key] = cpp_setting(cpp[0], key)
        entry["per_round"] = {
            "cpp_update_ms": [run["update_ms"] for run in cpp],
            "python_update_ms": [run["update_ms"] for run in py],
            "cpp_action_us": [run["action_us"] for run in cpp],
            "python_action_us": [run["action_us"] for run in py],
        }
        report[name] = entry
    return report


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--agent", choices=sorted(AGENTS), default="lac",
                        help="agent of a single timing run")
    parser.add_argument("--updates", type=int, default=40, help="timed updates")
    parser.add_argument("--warmup", type=int, default=5, help="untimed updates first")
    parser.add_argument("--observation-dim", type=int, default=16)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--check", action="store_true",
                        help="fixed-seed losses of the first updates and sanity checks")
    parser.add_argument("--compare", action="store_true",
                        help="interleave C++ and Python runs in fresh processes")
    parser.add_argument("--guidedrl", help="the guidedrl binary (with --compare)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of --compare")
    parser.add_argument("--agents", default="lac,sac", help="agents of --compare")
    parser.add_argument("--cpp-backend", choices=["auto", "autograd", "fused"], default="auto",
                        help="--compare: agent.backend of the C++ side (td3 has autograd only)")
    parser.add_argument("--tuned-malloc", action="store_true",
                        help="--compare: give the Python processes guidedrl's glibc malloc "
                             "thresholds (MALLOC_*_ environment variables)")
    args = parser.parse_args()
    if args.updates < 1 or args.warmup < 0 or args.rounds < 1 or args.observation_dim < 1:
        parser.error("--updates, --rounds, --observation-dim must be positive, --warmup >= 0")
    if args.compare and any(a not in AGENTS for a in args.agents.split(",")):
        parser.error(f"--agents: expected a comma-separated subset of {','.join(sorted(AGENTS))}")

    torch.set_num_threads(1)
    if args.compare:
        report = compare(args)
    elif args.check:
        report = check_all(args.observation_dim, args.seed)
    else:
        report = bench(args.agent, args.observation_dim, args.updates, args.warmup, args.seed)
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
