"""The Rerun recording of a capture holds the wood the planner plans around."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from control.interfaces import RGBDFrame
from control.robot.planning import Capsule
from control.sequencer import CaptureRecord

rr = pytest.importorskip("rerun", reason="the Rerun SDK is not installed (the viz extra)")

from leaftwin.viewer import RerunViewer  # noqa: E402 (needs the SDK)


class Recorder:
    """A recording stream that keeps what is logged: (entity path, archetype)."""

    def __init__(self) -> None:
        self.logged: list[tuple[str, object]] = []

    def set_time(self, *args, **kwargs) -> None:
        return None

    def log(self, path: str, archetype: object, static: bool = False) -> None:
        self.logged.append((path, archetype))


def viewer() -> tuple[RerunViewer, Recorder]:
    view, recorder = RerunViewer(), Recorder()
    view.rr, view.rec, view._trial = rr, recorder, 0
    view.scene = SimpleNamespace(world=SimpleNamespace(time=1.5), T_world_base=lambda: np.eye(4))
    return view, recorder


def capture(index: int, wood: list[Capsule]) -> CaptureRecord:
    depth = np.zeros((6, 8), np.float32)
    depth[2:4, 2:6] = 0.5
    K = np.array([[6.0, 0, 4], [0, 6.0, 3], [0, 0, 1]])
    frame = RGBDFrame(depth, None, K, np.eye(4), 1.5)
    return CaptureRecord(index, 1.5, 0.0, 0.0, 8, [], frame, wood=wood)


def test_each_capture_logs_its_wood_as_capsules_in_the_base_frame():
    view, recorder = viewer()
    wood = [Capsule(np.array([0.4, 0.0, 0.3]), np.array([0.4, 0.0, 0.5]), 0.01, "wood_000"),
            Capsule(np.array([0.5, 0.1, 0.4]), np.array([0.6, 0.1, 0.4]), 0.006, "wood_001"),
            Capsule(np.array([0.3, 0.2, 0.6]), np.array([0.3, 0.2, 0.45]), 0.008, "wood_002")]
    view.on_capture(capture(0, wood), [])
    (path, logged), = [(p, a) for p, a in recorder.logged if p.endswith("wood")]
    assert path == "trial_0/world/base/wood" and isinstance(logged, rr.Capsules3D)
    lengths = logged.lengths.as_arrow_array().to_pylist()
    np.testing.assert_allclose(lengths, [0.2, 0.1, 0.15], rtol=1e-6)
    np.testing.assert_allclose(logged.radii.as_arrow_array().to_pylist(), [0.01, 0.006, 0.008],
                               rtol=1e-6)
    starts = np.array(logged.translations.as_arrow_array().to_pylist())
    turns = Rotation.from_quat(np.array(logged.quaternions.as_arrow_array().to_pylist()))
    ends = starts + turns.apply(np.array([0.0, 0.0, 1.0])) * np.array(lengths)[:, None]
    np.testing.assert_allclose(ends, [c.p_to for c in wood], atol=1e-6)  # +z onto each axis
    assert logged.labels.as_arrow_array().to_pylist() == ["wood_000", "wood_001", "wood_002"]


def test_a_capture_without_wood_clears_the_last_one():
    view, recorder = viewer()
    view.on_capture(capture(1, []), [])
    (_, logged), = [(p, a) for p, a in recorder.logged if p.endswith("wood")]
    assert isinstance(logged, rr.Clear)
