"""The small twin the retrieval tests run: a preset file of the indoor pneumatic scene.

One trial or two, a short queue and the camera at 424 x 240, so a whole trial takes seconds;
each test says what it changes (`small_preset(folder, seed=1, max_queue=6, approach="paper")`)
and runs the file as a user would (`leaftwin bench --config FILE`) or loads it
(`small_config`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from benchmarks.retrieval import RetrievalConfig
from leaftwin.config import load_preset


def small_preset(folder: Path, name: str = "small", *, seed: int = 0, trials: int = 1,
                 max_queue: int = 1, approach: str | None = None,
                 camera_resolution: tuple[int, int] | None = (424, 240)) -> Path:
    """Writes `folder/NAME.toml` and returns its path.

    Args:
        folder: where. name: the preset's name (the file's stem, recorded in the results).
        seed, trials: the `[bench]` section's. max_queue: detections considered per capture.
        approach: the method ('paper': every workspace candidate attempted); None: the
            preset's default.
        camera_resolution: (width, height) [px]; None: the scene's default.
    """
    scene = '[scene]\nsetting = "indoor"\nee = "pneumatic"\n'
    if camera_resolution is not None:
        scene += f"camera_resolution = [{camera_resolution[0]}, {camera_resolution[1]}]\n"
    bench = f"[bench]\nseed = {seed}\ntrials = {trials}\ndistance = [0.2, 0.4]\n"
    sequencer = "[bench.sequencer]\n" + (f'approach = "{approach}"\n' if approach else "")
    sequencer += f"max_queue = {max_queue}\n"
    path = Path(folder) / f"{name}.toml"
    path.write_text("\n".join((scene, bench, sequencer)))
    return path


def small_config(path: Path, **changes: Any) -> RetrievalConfig:
    """The run a preset file describes, as `leaftwin bench --config FILE` builds it."""
    preset = load_preset(path)
    return RetrievalConfig(**preset.components(), name=preset.name, bench=preset.bench,
                           **changes)
