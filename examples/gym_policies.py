"""The Gymnasium environment ``stratotrack/AirshipTracking-v0`` flown by two policies that
train nothing: a random policy and a PD policy on the observation (the tracking errors).

    python examples/gym_policies.py                     # 120 s episodes (1200 steps of 0.1 s)
    STRATOTRACK_EXAMPLE_T_FINAL=10 python examples/gym_policies.py

The PD policy commands the body wrench (``action="tau"``): ``tau = -K_p z1 - K_d z2`` in error
coordinates rotated into the body (``R^T``; docs/model.md section 5), normalised by the
environment's ``tau_scale`` and clipped to [-1, 1]. Prints each policy's return, its final
position error and how its episode ended, and writes ``gym_policies.csv`` (one row per policy)
to the output folder.
"""

import csv
import os
import pathlib
import tempfile

import gymnasium as gym
import numpy as np

import stratotrack.gym  # noqa: F401  (registers the environment's id)
from stratotrack.controllers.kinematics import r_matrix

T_FINAL_S = float(os.environ.get("STRATOTRACK_EXAMPLE_T_FINAL", "120"))
OUT = pathlib.Path(os.environ.get("STRATOTRACK_EXAMPLE_OUT") or tempfile.mkdtemp(prefix="stratotrack-"))
OUT.mkdir(parents=True, exist_ok=True)


def random_policy(env):
    return lambda obs: env.action_space.sample()


def pd_policy(env, k_p=(2e5, 2e5, 2e5, 20.0, 20.0, 20.0), k_d=(2e6, 2e6, 2e6, 600.0, 600.0, 600.0)):
    """``tau = -K_p z1 - K_d z2`` (N m / rad and N / m; N m s / rad and N s / m), as a body
    wrench ``R^T tau``, normalised by the environment's scale."""
    k_p, k_d = np.asarray(k_p), np.asarray(k_d)
    scale = env.unwrapped.command(np.ones(6))  # tau_scale: the wrench at a = 1

    def act(obs):
        z1, z2, gamma = obs[0:6], obs[6:12], obs[18:21]
        tau = -(k_p * z1 + k_d * z2)
        wrench = r_matrix(gamma).T @ tau
        return np.clip(wrench / scale, -1.0, 1.0).astype(np.float32)

    return act


def episode(env, policy, seed):
    obs, info = env.reset(seed=seed)
    env.action_space.seed(seed)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
        steps += 1
        if terminated or truncated:
            end = info.get("error", "truncated at t_final") if terminated else "truncated at t_final"
            return {"return": total, "steps": steps, "t_end_s": info["t_s"],
                    "final_position_error_m": info["position_error_m"], "end": end}


rows = []
for name, make_policy, action in (("random", random_policy, "actuators"), ("pd", pd_policy, "tau")):
    env = gym.make("stratotrack/AirshipTracking-v0", t_final_s=T_FINAL_S, action=action)
    row = {"policy": name, **episode(env, make_policy(env), seed=1)}
    rows.append(row)
    print(f"{name:7s} return {row['return']:10.2f}  steps {row['steps']:5d}  final position error "
          f"{row['final_position_error_m']:8.2f} m  ({row['end']})")
    env.close()

with open(OUT / "gym_policies.csv", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
print(f"wrote {OUT / 'gym_policies.csv'}")
