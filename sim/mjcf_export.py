"""Writes an assembled PyMJCF model as one self-contained MJCF file.

PyMJCF keeps in-memory assets (the leaves' binary .msh meshes) beside the XML; MJCF can carry a
mesh inline as `vertex` and `face` attributes instead, which is what this module does.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np


def decode_msh(blob: bytes) -> tuple[np.ndarray, np.ndarray]:
    """Returns (vertices (V, 3) float32, faces (F, 3) int32) of MuJoCo's binary .msh format.

    Raises:
        ValueError: when the blob is not a .msh without normals and texture coordinates.
    """
    if len(blob) < 16:
        raise ValueError("a .msh blob needs a 16-byte header")
    n_vert, n_normal, n_tex, n_face = np.frombuffer(blob[:16], dtype="<i4")
    expected = 16 + 12 * n_vert + 12 * n_normal + 8 * n_tex + 12 * n_face
    if n_normal or n_tex or len(blob) != expected:
        raise ValueError(f".msh blob of {len(blob)} bytes does not match its header")
    vertices = np.frombuffer(blob[16 : 16 + 12 * n_vert], dtype="<f4").reshape(-1, 3)
    faces = np.frombuffer(blob[16 + 12 * n_vert :], dtype="<i4").reshape(-1, 3)
    return vertices, faces


def inline_assets(xml: str, assets: dict[str, bytes]) -> str:
    """Returns `xml` with every mesh file that is in `assets` written inline.

    Raises:
        ValueError: when a referenced asset is not a mesh that can be inlined.
    """
    root = ET.fromstring(xml)
    inlined = set()
    for mesh in root.iter("mesh"):
        name = mesh.get("file")
        if name is None or name not in assets:
            continue
        vertices, faces = decode_msh(assets[name])
        del mesh.attrib["file"]
        mesh.set("vertex", " ".join(f"{v:.7g}" for v in vertices.reshape(-1)))
        mesh.set("face", " ".join(str(int(f)) for f in faces.reshape(-1)))
        inlined.add(name)
    leftover = sorted(set(assets) - inlined)
    if leftover:
        raise ValueError(f"assets that cannot be written inline: {leftover}")
    return ET.tostring(root, encoding="unicode")
