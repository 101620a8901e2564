"""Hinged leaves collide with the wood around them, not with the shoot they grow from."""

import numpy as np
import pytest

from control.robot import collision
from sim.testbed import build_testbed, hanging_leaf, twig

H = 0.6  # [m] height of the shoot the leaf hangs from
PUSH = 0.02  # [N] across the blade, toward the second twig (about twice the leaf's weight)


def _pushed_blade(wood_contact: bool) -> tuple[float, int]:
    """Pushes a hanging leaf's blade toward a twig 2 cm beside it for 1 s.

    Returns the blade centre's largest travel toward the twig [m] and the steps with a contact
    between the leaf and the twig.
    """
    leaf = hanging_leaf(0, [0.0, 0.0, H])  # blade across x, its face toward -y
    beside = twig(1, [-0.08, 0.02, H - 0.075], [0.08, 0.02, H - 0.075], radius=0.003)
    bed = build_testbed("electrical", [leaf], [twig(0, [-0.05, 0.0, H], [0.05, 0.0, H]), beside],
                        firmware=False)
    bed.place(np.array([0.5, 0.5, 0.2]))  # the tool out of the way
    model, data = bed.world.model, bed.world.data
    slot = bed.leaves.hinged.ids[bed.leaves.hinged.slot_of_leaf[0]]
    if not wood_contact:
        geoms = slot.collision_geoms
        model.geom_conaffinity[geoms] &= ~collision.WOOD
    wood = model.geom("branch_001").id
    start = bed.leaves.ground_truth(data)[0].center[1]
    travel, touching = 0.0, 0
    for _ in range(int(1.0 / bed.world.timestep)):
        data.xfrc_applied[slot.tip_body, 1] = PUSH
        bed.world.step()
        travel = max(travel, bed.leaves.ground_truth(data)[0].center[1] - start)
        pairs = data.contact.geom[: data.ncon]
        touching += bool(np.any(pairs == wood))
    return travel, touching


def test_a_pushed_blade_stops_at_the_twig_beside_it():
    travel, touching = _pushed_blade(wood_contact=True)
    assert touching > 0
    assert travel < 0.02  # the twig's axis is 2 cm away: the blade stays on this side


def test_without_wood_contact_the_same_push_carries_the_blade_through_the_twig():
    travel, touching = _pushed_blade(wood_contact=False)
    assert touching == 0
    assert travel > 0.02


@pytest.mark.parametrize("seed", [0])
def test_a_freshly_hinged_crown_rests_without_touching_its_wood(seed):
    from sim.config import SceneConfig
    from sim.scene import build_scene

    scene = build_scene(SceneConfig(ee="pneumatic"), seed)
    model, data = scene.model, scene.data
    leaf_geoms = (model.geom_contype & collision.LEAF) > 0
    assert np.any(leaf_geoms & ((model.geom_conaffinity & collision.WOOD) > 0))
    q0 = data.qpos.copy()
    scene.world.sleep(0.5)
    wood = model.geom_contype == collision.WOOD_CONTYPE
    leafy = scene.leaves.leaf_of_geom >= 0
    pairs = data.contact.geom[: data.ncon]
    assert not np.any((wood[pairs[:, 0]] & leafy[pairs[:, 1]]) | (wood[pairs[:, 1]]
                                                                   & leafy[pairs[:, 0]]))
    hinges = scene.leaves.hinged.dofs()
    assert np.abs(data.qvel[hinges]).max() < 1e-2
    assert np.abs(data.qpos - q0).max() < 1e-3
