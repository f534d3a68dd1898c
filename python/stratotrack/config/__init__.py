"""Configuration: the scenario and its parts (plant, trajectories, controllers, actuators, wind), the presets and
the TOML files. The lowest layer: it imports no other layer."""
