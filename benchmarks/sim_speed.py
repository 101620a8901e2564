"""How fast the twin is: scene build time, physics speed with the arm in the canopy, depth fps.

Run: `python -m benchmarks.sim_speed [--json PATH] [--repeats N]`. Timings are wall clock on one
core (MuJoCo's physics is single-threaded; the software renderer is limited to one thread).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

GOALS = {"build_s": 2.0, "realtime_factor": 10.0, "depth_fps": 15.0}


def build_time(setting: str, seed: int, repeats: int) -> tuple[float, object]:
    """Returns the median build time of a scene [s] and the last scene built."""
    from sim.scene import SceneConfig, build_scene

    times, scene = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        scene = build_scene(SceneConfig(setting=setting), seed)
        times.append(time.perf_counter() - start)
    return float(np.median(times)), scene


def canopy_sweep_targets(scene, t: np.ndarray) -> np.ndarray:
    """Returns (T, 6) joint targets [rad] that swing the arm's wrist through the canopy ahead."""
    q0 = scene.data.qpos[scene.arm_qpos_index].copy()
    phase = 2 * np.pi * t[:, None] / 4.0  # one sweep every 4 s
    amplitude = np.array([0.35, 0.25, 0.25, 0.3, 0.3, 0.3])
    return q0 + amplitude * np.sin(phase + np.arange(6))


def physics_speed(scene, seconds: float, chunk: int = 100) -> dict[str, float]:
    """Steps the scene with the arm sweeping through the leaves; returns speed and contacts.

    Besides the whole run's real-time factor, the fastest `chunk`-step stretch is reported: on a
    shared machine it is the figure least disturbed by other processes.
    """
    import mujoco

    model, data = scene.model, scene.data
    n = int(seconds / model.opt.timestep)
    targets = canopy_sweep_targets(scene, np.arange(n) * model.opt.timestep)
    leaf_geoms = scene.leaves.leaf_of_geom >= 0
    touching, chunk_times = 0, []
    start = chunk_start = time.perf_counter()
    for k in range(n):
        data.ctrl[scene.arm_ctrl_index] = targets[k]
        mujoco.mj_step(model, data)
        touching += int(np.any(leaf_geoms[data.contact.geom[: data.ncon]]))
        if (k + 1) % chunk == 0:
            now = time.perf_counter()
            chunk_times.append(now - chunk_start)
            chunk_start = now
    wall = time.perf_counter() - start
    best = chunk * model.opt.timestep / min(chunk_times) if chunk_times else float("nan")
    return {"realtime_factor": seconds / wall, "realtime_factor_best_chunk": best,
            "steps_per_s": n / wall, "share_of_steps_touching_leaves": touching / n}


def depth_fps(scene, frames: int) -> dict[str, float]:
    """Returns frames per second of 848x480 depth renders, ideal and with the D435i noise."""
    from sim.camera import SimCamera
    from sim.depth_noise import D435iNoise

    result = {}
    for label, noise in (("depth_fps", D435iNoise(enabled=False)), ("noisy_depth_fps", None)):
        with SimCamera(scene, noise=noise, segmentation=False) as camera:
            camera.capture(with_rgb=False)  # warm-up: GL context and buffers
            start = time.perf_counter()
            for _ in range(frames):
                camera.capture(with_rgb=False)
            result[label] = frames / (time.perf_counter() - start)
    return result


def run(seed: int = 0, repeats: int = 3, seconds: float = 4.0, frames: int = 30) -> dict:
    """Measures both settings and returns the figures with the goals."""
    report: dict = {"seed": seed, "goals": GOALS, "settings": {}}
    for setting in ("indoor", "field"):
        build_s, scene = build_time(setting, seed, repeats)
        row = {"build_s": build_s, "leaves": len(scene.tree.leaves),
               "dynamic_leaves": int(scene.dynamic.sum()), "bodies": scene.model.nbody,
               "geoms": scene.model.ngeom}
        row.update(physics_speed(scene, seconds))
        row.update(depth_fps(scene, frames))
        report["settings"][setting] = row
    return report


def print_report(report: dict) -> None:
    """Prints the figures as a table beside the goals."""
    print(f"{'setting':8} {'leaves':>6} {'dyn':>4} {'build [s]':>9} {'x realtime':>10} "
          f"{'(best)':>7} {'depth fps':>9} {'noisy fps':>9} {'in leaves':>9}")
    for setting, row in report["settings"].items():
        print(f"{setting:8} {row['leaves']:6d} {row['dynamic_leaves']:4d} {row['build_s']:9.2f} "
              f"{row['realtime_factor']:10.1f} {row['realtime_factor_best_chunk']:7.1f} "
              f"{row['depth_fps']:9.1f} {row['noisy_depth_fps']:9.1f} "
              f"{row['share_of_steps_touching_leaves']:9.0%}")
    goals = report["goals"]
    print(f"goals: build < {goals['build_s']} s indoor, >= {goals['realtime_factor']}x real time, "
          f">= {goals['depth_fps']} depth fps")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3, help="builds per setting (median)")
    parser.add_argument("--seconds", type=float, default=4.0, help="simulated time per setting")
    parser.add_argument("--frames", type=int, default=30, help="depth frames per setting")
    parser.add_argument("--json", type=Path, help="write the figures here")
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    report = run(args.seed, args.repeats, args.seconds, args.frames)
    print_report(report)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
