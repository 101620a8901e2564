"""The approachable leaves of a scene, found once and cached on disk by the scene's geometry.

Planning every hinged leaf of a tree takes seconds; the answer depends only on the tree, the
robot's start pose, the tool and the planner's settings, so it is kept under
`$XDG_CACHE_HOME/leaftwin` (or `~/.cache/leaftwin`) keyed by a hash of those, as the planner's
reachability map is. A changed tree, pose or planner gives a new key, never a stale answer.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from control.approach import PlanConfig
from sim.scene import Scene

_VERSION = 2  # bump when what counts as approachable changes


def cached_candidates(scene: Scene, q_start: np.ndarray, planning: PlanConfig,
                      find: Callable[[], tuple[int, ...]]) -> tuple[int, ...]:
    """The scene's candidates from the disk cache, or `find()` (then stored).

    Args:
        scene: the scene.
        q_start: (6,) the arm's start pose [rad].
        planning: the settings of the planner `find` uses (part of the key).
        find: finds the candidates when the cache has none.
    """
    path = _cache_path(_key(scene, q_start, planning))
    try:
        return tuple(int(i) for i in json.loads(path.read_text())["candidates"])
    except (OSError, ValueError, KeyError, TypeError):
        pass
    found = find()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"candidates": list(found)}))
        os.replace(tmp, path)
    except OSError:
        pass  # a read-only cache only costs the search next time
    return found


def _key(scene: Scene, q_start: np.ndarray, planning: PlanConfig) -> bytes:
    tree, config = scene.tree, scene.config
    leaves = np.array([np.concatenate([leaf.petiole_base, leaf.blade_base, leaf.tip,
                                       leaf.R.ravel(), [leaf.length, leaf.width]])
                       for leaf in tree.leaves])
    wood = np.array([np.concatenate([b.start, b.end, [b.radius]]) for b in tree.branches])
    arrays = (leaves, wood, scene.T_world_tree, scene.T_world_base(), np.asarray(q_start),
              scene.leaves.reachable.astype(float), np.array([_VERSION, config.joint5_real_limit]))
    text = f"{config.ee}|{config.setting}|{planning!r}".encode()
    return text + b"".join(np.ascontiguousarray(a, dtype=float).tobytes() for a in arrays)


def _cache_path(key: bytes) -> Path:
    root = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "leaftwin"
    return root / f"approach_candidates_{hashlib.sha1(key).hexdigest()[:16]}.json"
