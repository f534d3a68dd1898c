"""Results of runs and their metrics."""
