"""A Gymnasium environment of airship trajectory tracking (``pip install "stratotrack[gym]"``).

>>> import gymnasium as gym
>>> import stratotrack.gym                      # registers the id
>>> env = gym.make("stratotrack/AirshipTracking-v0", t_final_s=60.0)
>>> obs, info = env.reset(seed=1)
>>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

``gym.make("stratotrack.gym:stratotrack/AirshipTracking-v0")`` imports this module itself. See
:class:`AirshipTrackingEnv` for the action, observation, reward and episodes.
"""

from gymnasium.envs.registration import register, registry

from .env import ENV_ID, OBS_LABELS, AirshipTrackingEnv

__all__ = ["AirshipTrackingEnv", "ENV_ID", "OBS_LABELS"]

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="stratotrack.gym.env:AirshipTrackingEnv")
