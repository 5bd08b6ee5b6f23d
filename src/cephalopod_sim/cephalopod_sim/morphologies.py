"""The shipped morphologies (config/*.yaml) by name, or any shell YAML by path."""
from __future__ import annotations

from pathlib import Path

from cephalopod_common.nodes import shipped_file


def config_path(config: str) -> Path:
    """A shipped morphology by name (``prototype``, ``modified``) or a YAML path."""
    if config.endswith((".yaml", ".yml")) or "/" in config:
        return Path(config).expanduser()
    return shipped_file("cephalopod_sim", f"config/{config}.yaml")
