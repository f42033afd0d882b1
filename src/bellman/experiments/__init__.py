"""Experiments: one module per study, each a frozen config and ``run(config) -> result``."""
