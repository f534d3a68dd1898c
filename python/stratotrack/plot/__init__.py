"""All figures: the paper's, the realism figures and the study figures. Results are taken duck-typed."""
