"""Checks for the system libraries the twin loads at run time, naming the package to install.

Python wheels cannot ship these: Open3D links against libusb, headless MuJoCo rendering needs an
EGL loader with Mesa's software driver, or OSMesa as the fallback.
"""

from __future__ import annotations

import ctypes
import glob
import os
from dataclasses import dataclass


class MissingSystemLibrary(RuntimeError):
    """A shared library is missing; the message names the Debian package and the command."""


@dataclass(frozen=True)
class SystemLibrary:
    """A shared library and the Debian/Ubuntu package that provides it."""

    soname: str
    package: str
    purpose: str


LIBUSB = SystemLibrary("libusb-1.0.so.0", "libusb-1.0-0", "Open3D (point-cloud perception)")
EGL = SystemLibrary("libEGL.so.1", "libegl1", "headless MuJoCo rendering (MUJOCO_GL=egl)")
OSMESA = SystemLibrary("libOSMesa.so.8", "libosmesa6", "software rendering (MUJOCO_GL=osmesa)")
MESA_DRI_PACKAGE = "libgl1-mesa-dri"
_DRI_GLOBS = ("/usr/lib/*/dri/swrast_dri.so", "/usr/lib/dri/swrast_dri.so", "/usr/lib64/dri/*.so")


def install_hint(*packages: str) -> str:
    """Returns the exact install command for Debian/Ubuntu packages."""
    return f"sudo apt-get install -y {' '.join(packages)}"


def is_loadable(library: SystemLibrary) -> bool:
    """True when the dynamic loader finds `library`."""
    try:
        ctypes.CDLL(library.soname)
    except OSError:
        return False
    return True


def require(library: SystemLibrary) -> None:
    """Raises MissingSystemLibrary, naming the package, when `library` cannot be loaded."""
    if not is_loadable(library):
        raise MissingSystemLibrary(
            f"{library.soname} is missing; it is needed for {library.purpose}. "
            f"Install the package {library.package}: {install_hint(library.package)}"
        )


def has_mesa_dri_driver() -> bool:
    """True when Mesa's software DRI driver (used by EGL without a GPU) is installed."""
    return any(glob.glob(pattern) for pattern in _DRI_GLOBS)


def choose_gl_backend() -> str:
    """Returns the MuJoCo GL backend to use: MUJOCO_GL if set, else EGL, else OSMesa.

    Raises:
        MissingSystemLibrary: when neither backend can work, naming the packages to install.
    """
    if os.environ.get("MUJOCO_GL"):
        return os.environ["MUJOCO_GL"]
    if is_loadable(EGL):
        return "egl"
    if is_loadable(OSMESA):
        return "osmesa"
    raise MissingSystemLibrary(
        "no headless OpenGL found for MuJoCo rendering. Install the packages "
        f"{EGL.package} and {MESA_DRI_PACKAGE} (or {OSMESA.package}): "
        f"{install_hint(EGL.package, MESA_DRI_PACKAGE)}"
    )


def explain_load_error(error: BaseException) -> str | None:
    """Maps an ImportError/OSError about a known shared library to an install message."""
    text = str(error)
    for library in (LIBUSB, EGL, OSMESA):
        if library.soname.split(".so")[0] in text:
            return (
                f"{text}\n{library.soname} comes from the package {library.package}: "
                f"{install_hint(library.package)}"
            )
    if "swrast" in text or "DRI" in text:
        return f"{text}\nMesa's DRI drivers: {install_hint(MESA_DRI_PACKAGE)}"
    return None
