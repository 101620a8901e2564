"""Fragments of one leaf, crossed by a nearer one, are joined into one blade."""

import functools

import leaf_clouds as lc
import numpy as np

from perception.leaf import DetectorConfig, detect_leaves


def _leaf(centre, midrib, width=0.048, petiole=0.02):
    """A 90 mm leaf facing the camera, its petiole toward -midrib."""
    T = lc.frame_from(np.asarray(centre, float), np.asarray(midrib, float),
                      np.array([0.0, 0.0, -1.0]))
    return lc.Leaf(T, 0.09, width, 3.0, 8.0, petiole)


@functools.cache
def _found(second_depth: float | None, rejoin: bool):
    """Detections by leaf behind a narrow leaf crossing at x = 0, 3 cm nearer.

    Behind it, one leaf at z 0.30 m (`second_depth` None), or two whose ends meet behind it,
    the second at `second_depth` [m].
    """
    front = _leaf([0.0, 0.0, 0.27], [0.0, 1.0, 0.0], width=0.016)
    if second_depth is None:
        leaves = [_leaf([0.0, 0.0, 0.30], [1.0, 0.0, 0.0]), front]
    else:
        leaves = [_leaf([-0.05, 0.0, 0.30], [1.0, 0.0, 0.0]), front,
                  _leaf([0.05, 0.0, second_depth], [1.0, 0.0, 0.0])]
    frame = lc.render(lc.Scene(leaves=leaves), seed=0)
    config = DetectorConfig().with_(rejoin=rejoin)
    out: dict[int, list] = {}
    for d in detect_leaves(frame.points, frame.colors, config):
        out.setdefault(lc.leaf_of(frame, d.points)[0], []).append(d)
    return out


def test_a_leaf_crossed_by_a_nearer_one_is_one_detection():
    apart = _found(None, rejoin=False)[0]
    assert len(apart) == 2  # the two sides of the crossing leaf, each too short
    assert max(d.dimensions[0] for d in apart) < 0.06
    joined = _found(None, rejoin=True)[0]
    assert len(joined) == 1
    assert joined[0].dimensions[0] > 0.08  # the whole 90 mm blade, the hidden band included
    assert np.linalg.norm(joined[0].position - np.array([0.0, 0.0, 0.30])) < 0.01


def test_two_leaves_on_two_surfaces_meeting_behind_a_nearer_one_stay_apart():
    found = _found(0.32, rejoin=True)  # 2 cm apart in depth where they meet
    assert len(found.get(0, [])) == 1 and len(found.get(2, [])) == 1
    assert all(found[k][0].dimensions[0] < 0.1 for k in (0, 2))
