"""Gymnasium steps per second of ``stratotrack/AirshipTracking-v0`` at a 0.1 s control period
on one core (the default stratosphere scenario: physical actuators, wind and turbulence; RK4
at dt = 0.02 s, 5 steps of the core per environment step).

    python benches/gym_steps.py [--steps 20000] [--repeats 3] [--action actuators|tau]

Pins the process to one CPU (``os.sched_setaffinity``, where available), draws the random
actions beforehand (not timed), runs episodes of ``--t-final`` s back to back (a ``reset``
between them is timed too) and prints the best of ``--repeats`` rounds, in CPU time
(``time.process_time``: the machine is shared, wall time counts the other processes' load).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import gymnasium as gym
import numpy as np

import stratotrack.gym  # noqa: F401


def steps_per_second(env, actions: np.ndarray) -> float:
    env.reset(seed=0)
    start = time.process_time()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return len(actions) / (time.process_time() - start)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--t-final", type=float, default=300.0)
    ap.add_argument("--action", default="actuators", choices=("actuators", "tau"))
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    env = gym.make("stratotrack/AirshipTracking-v0", control_period_s=0.1, t_final_s=args.t_final,
                   action=args.action).unwrapped  # no wrappers: the environment's own cost
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, (args.steps, 6)).astype(np.float32)
    best = max(steps_per_second(env, actions) for _ in range(args.repeats))
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs (pinned to one)")
    print(f"gym steps per second at a 0.1 s control period (action {args.action!r}, best of "
          f"{args.repeats} x {args.steps} steps): {best:,.0f}")


if __name__ == "__main__":
    main()
