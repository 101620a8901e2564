"""Collision bitmasks shared by every model in the scene.

MuJoCo makes a contact between two geoms when (contype1 & conaffinity2) or
(contype2 & conaffinity1) is non-zero. The masks below give: the robot collides with itself,
leaves, wood and ground; leaves touch the ground; wood and ground touch only the robot. Static
leaves have no collision geoms at all (a leaf the robot can touch on a motion is hinged for it);
the hinged leaves add bits at run time so that they also touch each other and the wood where they
do not overlap at rest (`sim.leaves.touch`), and static wood never tests against static leaves.
"""

ROBOT = 1
LEAF = 2
WOOD = 4
GROUND = 8

ROBOT_CONTYPE, ROBOT_CONAFFINITY = ROBOT, ROBOT | LEAF | WOOD | GROUND
LEAF_CONTYPE, LEAF_CONAFFINITY = LEAF, GROUND
WOOD_CONTYPE, WOOD_CONAFFINITY = WOOD, 0
GROUND_CONTYPE, GROUND_CONAFFINITY = GROUND, 0
