"""Hydra config groups contributed by this plugin (registered under aga_studio.configs)."""
