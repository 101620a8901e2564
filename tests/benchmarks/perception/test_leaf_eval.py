"""The twin evaluation: wrist poses, touching leaves, argument checks, one frame end to end."""

import json

import numpy as np
import pytest

import benchmarks.perception.evaluate as pe
from benchmarks.perception.evaluate import EvalConfig
from control.geometry import look_at
from leaftwin.cli import main
from perception.leaf.scoring.metrics import touching_leaves


def test_look_at_is_an_optical_frame_facing_the_target():
    eye, target = np.array([1.0, 0.5, 1.2]), np.array([0.2, 0.1, 1.0])
    T = look_at(eye, target, 0.1)
    R = T[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R[:, 2], (target - eye) / np.linalg.norm(target - eye))
    assert R[:, 1] @ [0, 0, -1] > 0.9  # image down is world down, nearly


def test_touching_leaves_share_a_whorl_and_a_depth():
    labels = np.array([[0, 0, 1, 1, 2, 2]])
    depth = np.array([[0.3, 0.3, 0.305, 0.3, 0.5, 0.5]])
    assert touching_leaves(labels, depth, np.array([7, 7, 7])) == {0, 1}  # 1-2 differ in depth
    assert touching_leaves(labels, depth, np.array([7, 8, 8])) == set()  # 0-1 on other shoots


@pytest.fixture
def no_rendering(monkeypatch):
    """Fails the test if the evaluation starts rendering views."""
    def render(*args, **kwargs):
        raise AssertionError("the evaluation started before its arguments were checked")
    monkeypatch.setattr(pe, "twin_views", render)


@pytest.mark.parametrize("distance, words", [
    (("0.5", "0.2"), "distance 0.5 0.2: NEAR must be below FAR"),
    (("-1", "0.3"), "distance -1 0.3: NEAR must be a finite distance > 0"),
    (("5", "9"), "distance 5 9: FAR must be at most 2.1 m"),
    (("nan", "0.3"), "NEAR must be a finite"),
])
def test_bad_distance_bands_name_the_typed_values(tmp_path, capsys, no_rendering, distance,
                                                  words):
    out = tmp_path / "eval.json"
    assert main(["perceive-eval", "--distance", *distance, "--json", str(out)]) == 2
    assert words in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("flag", ["--frames", "--search-frames"])
def test_zero_frames_are_refused_by_the_parser(tmp_path, capsys, flag):
    with pytest.raises(SystemExit) as stop:
        main(["perceive-eval", "--search", flag, "0", "--json", str(tmp_path / "e.json")])
    assert stop.value.code == 2
    assert f"argument {flag}: must be >= 1, got 0" in capsys.readouterr().err


def test_a_folder_as_json_fails_before_the_evaluation(tmp_path, capsys, no_rendering):
    assert main(["perceive-eval", "--json", str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err
    (tmp_path / "file").write_text("x")
    assert main(["perceive-eval", "--json", str(tmp_path / "file" / "e.json")]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err


def test_eval_config_checks_its_fields():
    assert EvalConfig(setting="field").band == (0.2, 0.5)
    assert EvalConfig(distance=(0.5, 1.6)).band == (0.5, 1.6)
    for changes in ({"setting": "orchard"}, {"detector": "deep"}, {"frames": 0},
                    {"search_frames": 0}, {"distance": (0.3, 0.3)}):
        with pytest.raises(ValueError):
            EvalConfig(**changes)


def test_the_module_entry_hands_its_arguments_to_the_cli():
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "benchmarks.perception.evaluate", "--help"],
                         capture_output=True, text=True)
    assert out.returncode == 0 and "usage: leaftwin perceive-eval" in out.stdout


@pytest.mark.slow
def test_perceive_eval_on_one_twin_frame(tmp_path, capsys):
    out = tmp_path / "eval.json"
    code = main(["perceive-eval", "--setting", "indoor", "--frames", "1", "--seed", "3",
                 "--json", str(out)])
    assert code == 0
    result = json.loads(out.read_text())
    summary = result["summary"]
    assert summary["frames"] == 1 and summary["eligible"] > 0
    assert summary["detection_rate"] >= 0.6
    for group in ("all", "candidates", "targets", "confident"):
        cutter = result[group]
        assert set(cutter["blade_base_error_mm"]) == set(cutter["tip_error_mm"]) == {
            "median", "p90"}
        for share in ("stem_tip_correct", "cut_point_inside"):
            assert cutter[share] is None or 0.0 <= cutter[share] <= 1.0
    assert result["all"]["n"] == len(summary["cutter_detections"]) > 0
    assert result["targets"]["n"] <= result["candidates"]["n"] <= result["all"]["n"]
    assert sum(row["n"] for row in summary["reliability"]["all"]["bins"]) == summary["detections"]
    printed = capsys.readouterr()
    assert "detection (>= 60% visible)" in printed.out
    assert "true cut point in the opening" in printed.out
    # its plan on one line, and no progress bar when stderr is not a terminal
    assert printed.err == "perceive-eval: 1 view of the indoor twin, cloud detector\n"


def test_the_cutter_scoring_aims_where_the_planner_does():
    """The scoring's mirror of the planner (perception imports no control) stays the planner's."""
    from control.approach import LeafTarget
    from control.approach.target import approach_frames
    from perception.leaf import LeafDetection
    from perception.leaf.scoring.cutter import aimed_cut_point, opening_axes

    R = look_at(np.zeros(3), np.array([0.3, -0.2, 1.0]), 0.4)[:3, :3]
    det = LeafDetection(np.array([0.01, 0.02, 0.3]), R, (0.09, 0.05, 0.002),
                        np.array([0.01, 0.02, 0.3]) - 0.045 * R[:, 0],
                        np.array([0.01, 0.02, 0.3]) + 0.045 * R[:, 0], 100)
    T_base_camera = look_at(np.array([0.2, 0.1, 0.9]), np.array([0.6, 0.0, 0.8]), 0.1)
    target = LeafTarget.from_detection(det, T_base_camera)
    depth, margin = -0.0065, 0.010
    T_final, _ = approach_frames(target, depth, margin, flip=1)
    cutting = T_final[:3, 3] + depth * T_final[:3, 2]  # the cutting plane's centre
    R_bc, p_bc = T_base_camera[:3, :3], T_base_camera[:3, 3]
    np.testing.assert_allclose(cutting, R_bc @ aimed_cut_point(det, margin) + p_bc, atol=1e-12)
    np.testing.assert_allclose(T_final[:3, :3], R_bc @ opening_axes(det.rotation), atol=1e-12)


def test_candidates_are_the_sequencers_queue():
    from control.sequencer.queueing import build_queue

    class Workspace:
        def outside(self, T_offset, T_final):
            return "" if T_final[0, 3] < 0.5 else "beyond reach"

    class Planner:
        workspace = Workspace()
        spec = type("Spec", (), {"cutter_depth": -0.0065})()
        config = type("Config", (), {"cut_margin": 0.01})()

    from perception.leaf import LeafDetection

    def det(x):
        return LeafDetection(np.array([x, 0.0, 0.3]), np.eye(3), (0.09, 0.05, 0.002),
                             np.array([x - 0.045, 0, 0.3]), np.array([x + 0.045, 0, 0.3]), 50)

    dets = [det(0.8), det(0.1), det(0.3)]
    queue = pe.candidate_queue(Planner(), np.eye(4))
    assert queue(dets) == [False, True, True]
    attempts = build_queue(dets, np.eye(4), Planner(), capture=0)
    assert sorted(a.candidate for a in attempts) == sorted(queue(dets))


def test_calibration_fits_one_weight_per_feature_on_every_detection():
    from perception.leaf.blades.confidence import FEATURES
    from perception.leaf.scoring.metrics import FrameScore

    rng = np.random.default_rng(0)
    features, scores = [], []
    for _ in range(20):
        X = np.column_stack([np.ones(30), rng.uniform(size=(30, len(FEATURES) - 1))])
        usable = (rng.uniform(size=30) < X[:, 1]).astype(float)  # the score column decides
        features.append(X)
        scores.append(FrameScore(outcomes=[{"usable": u} for u in usable]))
    fitted = pe.calibration(features, scores)
    assert list(fitted["weights"]) == list(FEATURES) and fitted["detections"] == 600
    assert fitted["weights"]["score"] > 2.0
    assert fitted["calibration_error"] < 0.1
