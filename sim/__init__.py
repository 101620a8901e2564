"""The twin: scene assembly, procedural tree, RGB-D camera, cut physics and the sim drivers."""

import os

# Headless rendering by default; OSMesa is the fallback (see sim.render).
os.environ.setdefault("MUJOCO_GL", "egl")
