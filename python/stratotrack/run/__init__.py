"""The run layer: the simulator, batches, the integrators, the checks of the run arguments and the progress bar."""
