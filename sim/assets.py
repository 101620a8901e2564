"""Paths of the MJCF assets and loading them as PyMJCF models with the scene's name prefixes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from dm_control import mjcf

ASSETS_DIR = Path(__file__).resolve().parents[1] / "assets"
ARM_XML = ASSETS_DIR / "kinova_j2n6s300" / "j2n6s300.xml"
HUSKY_XML = ASSETS_DIR / "husky" / "husky.xml"
D435I_XML = ASSETS_DIR / "d435i" / "d435i.xml"
END_EFFECTORS = ("electrical", "pneumatic")


def end_effector_xml(kind: str) -> Path:
    """Returns the MJCF path of an end-effector: 'electrical' or 'pneumatic'."""
    if kind not in END_EFFECTORS:
        raise ValueError(f"unknown end-effector {kind!r}; choose one of {END_EFFECTORS}")
    return ASSETS_DIR / f"ee_{kind}" / f"ee_{kind}.xml"


def load(path: Path, model_name: str, keep_keys: bool = False) -> mjcf.RootElement:
    """Loads an asset as a PyMJCF model renamed `model_name` (the prefix its names get).

    Keyframes are dropped unless `keep_keys`: PyMJCF does not merge the keyframes of attached
    models, so in an assembly they would misalign with its qpos.
    """
    if not path.exists():
        raise FileNotFoundError(f"asset not found: {path}")
    root = mjcf.from_path(str(path))
    root.model = model_name
    if not keep_keys:
        for key in root.find_all("key"):
            key.remove()
    return root


def custom_numeric(root: mjcf.RootElement, name: str) -> np.ndarray:
    """Returns the data of a `<custom><numeric>` element of an asset."""
    element = root.find("numeric", name)
    if element is None:
        raise KeyError(f"{root.model} has no custom numeric {name!r}")
    return np.asarray(element.data, dtype=float)


def assemble_robot(ee: str, joint5_real_limit: bool = False) -> mjcf.RootElement:
    """Returns the Husky with the arm at `arm_mount`, the end-effector and the D435i on it.

    Names in the compiled model: the Husky's own are unprefixed; the arm's are `arm/...`, the
    end-effector's `arm/ee/...` and the camera's `arm/ee/camera/...`.
    """
    robot = load(HUSKY_XML, "leaftwin")
    arm = load(ARM_XML, "arm")
    if joint5_real_limit:
        arm.find("joint", "joint_5").range = custom_numeric(arm, "joint_5_real_range")
    tool = load(end_effector_xml(ee), "ee")
    camera = load(D435I_XML, "camera")
    tool.find("site", "camera_mount").attach(camera)
    arm.find("site", "attachment_site").attach(tool)
    robot.find("site", "arm_mount").attach(arm)
    return robot
