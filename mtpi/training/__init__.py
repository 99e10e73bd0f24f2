"""Training: one generic trainer (``trainer``), its checkpoints, loggers and validation metrics,
and ``pipeline`` which wires datasets, retargeter and policy from a config."""
