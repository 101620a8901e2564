"""The backdrop the twin's scenes share: offscreen buffers, a sky and a checkered ground plane.

The robot's scene, the capture testbed and the orchard field draw the same sky and ground, and
render offscreen at up to 1280 x 720; each sets its own lights, size and physics options.
"""

from __future__ import annotations

from collections.abc import Sequence

from dm_control import mjcf

from control.robot import collision

OFFSCREEN = (1280, 720)  # largest offscreen render [px]


def add_backdrop(root: mjcf.RootElement, material: str, size: Sequence[float],
                 texrepeat: Sequence[float], pos: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
    """Sets the offscreen buffer and adds the sky and the ground plane `ground`.

    Args:
        root: the model being built.
        material: name of the ground's checker texture and material.
        size: the plane's half sizes and grid spacing (x, y, spacing) [m].
        texrepeat: checker repeats over the plane (x, y).
        pos: the plane's centre [m].
    """
    root.visual.get_children("global").offwidth = OFFSCREEN[0]
    root.visual.get_children("global").offheight = OFFSCREEN[1]
    root.asset.add("texture", name="sky", type="skybox", builtin="gradient",
                   rgb1=[0.62, 0.75, 0.9], rgb2=[0.95, 0.95, 0.95], width=256, height=256)
    texture = root.asset.add("texture", name=material, type="2d", builtin="checker",
                             rgb1=[0.42, 0.38, 0.32], rgb2=[0.36, 0.33, 0.28], width=512,
                             height=512)
    root.asset.add("material", name=material, texture=texture, texrepeat=list(texrepeat))
    root.worldbody.add("geom", name="ground", type="plane", pos=list(pos), size=list(size),
                       material=material, contype=collision.GROUND_CONTYPE,
                       conaffinity=collision.GROUND_CONAFFINITY)
