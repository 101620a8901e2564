"""Loads the TOML presets in `configs/` into the components' dataclass configs."""

from __future__ import annotations

import tomllib
from dataclasses import fields
from pathlib import Path
from typing import Any

from sim.scene import SceneConfig

CONFIG_DIR = Path(__file__).resolve().parents[1] / "configs"
SECTIONS = ("scene", "bench", "hardware", "detector", "planner")


def preset_path(name_or_path: str | Path) -> Path:
    """Resolves a preset name ('indoor_electrical') or a path to a TOML file."""
    path = Path(name_or_path)
    if path.suffix != ".toml":
        path = CONFIG_DIR / f"{name_or_path}.toml"
    if not path.exists():
        presets = sorted(p.stem for p in CONFIG_DIR.glob("*.toml"))
        raise FileNotFoundError(f"no config {name_or_path!r}; presets: {presets}")
    return path


def load_config(name_or_path: str | Path) -> dict[str, Any]:
    """Reads a config file; unknown sections are an error that lists the valid ones."""
    path = preset_path(name_or_path)
    with path.open("rb") as handle:
        raw = tomllib.load(handle)
    unknown = set(raw) - set(SECTIONS)
    if unknown:
        raise ValueError(f"{path}: unknown sections {sorted(unknown)}; valid: {SECTIONS}")
    return raw


def scene_config(raw: dict[str, Any]) -> SceneConfig:
    """Builds the SceneConfig from a config's [scene] section."""
    section = dict(raw.get("scene", {}))
    valid = {f.name for f in fields(SceneConfig)}
    unknown = set(section) - valid
    if unknown:
        raise ValueError(f"[scene]: unknown keys {sorted(unknown)}; valid: {sorted(valid)}")
    if "camera_resolution" in section:
        section["camera_resolution"] = tuple(section["camera_resolution"])
    return SceneConfig(**section)
