"""The twin: scene assembly, procedural tree, RGB-D camera, cut physics and the sim drivers."""

import os as _os

from sim.system_libs import choose_gl_backend as _choose_gl_backend

# Headless rendering: EGL (Mesa's software driver works without a GPU), OSMesa as the fallback.
# Chosen before MuJoCo's renderer is first imported; an explicit MUJOCO_GL always wins.
_os.environ["MUJOCO_GL"] = _choose_gl_backend()
_os.environ.setdefault("PYOPENGL_PLATFORM", _os.environ["MUJOCO_GL"])
