"""The official MuJoCo Menagerie Shadow Hand E3M5, loaded from disk, never copied.

Looked for, in order: the ``root`` argument, the ``MENAGERIE_ROOT`` environment variable
(a folder holding ``shadow_hand/``), then the ``mujoco_menagerie`` package
(``pip install 'pianohand[menagerie]'``), which caches the model after one download.
"""

from __future__ import annotations

import os
from pathlib import Path

import mujoco

from pianohand import collision
from pianohand.errors import ModelNotFoundError
from pianohand.hand.shadow import add_distal_coupling, prefix_for

ROBOT = "shadow_hand"
_HOWTO = (
    "set MENAGERIE_ROOT to a folder holding shadow_hand/ (a mujoco_menagerie checkout) "
    "or pip install 'pianohand[menagerie]'"
)


def find_menagerie_xml(side: str = "right", root: str | os.PathLike | None = None) -> Path:
    """Path of the Menagerie ``<side>_hand.xml``; a clear error saying how to get it."""
    prefix_for(side)
    filename = f"{side}_hand.xml"
    base = root if root is not None else os.environ.get("MENAGERIE_ROOT")
    if base:
        path = Path(base).expanduser() / ROBOT / filename
        if not path.is_file():
            raise ModelNotFoundError(f"Menagerie Shadow Hand not found at {path}: {_HOWTO}")
        return path
    try:
        import mujoco_menagerie  # type: ignore[import-not-found]  # noqa: PLC0415  (optional: pianohand[menagerie])
    except ImportError:
        raise ModelNotFoundError(f"the Menagerie Shadow Hand is not available: {_HOWTO}") from None
    try:
        return Path(mujoco_menagerie.get(ROBOT).xml(f"{side}_hand"))
    except Exception as exc:  # the package raises its own errors for downloads and cache
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ModelNotFoundError(f"mujoco_menagerie could not provide the Shadow Hand ({first}): {_HOWTO}") from None


def load_menagerie_hand(side: str = "right", root: str | os.PathLike | None = None) -> mujoco.MjSpec:
    """MjSpec of the Menagerie hand as published (names prefixed ``rh_``/``lh_``, its meshes
    and materials too, so both hands fit in one scene), its forearm moved to the origin in
    the built-in hand's frame, with the same J1/J2 coupling spring as the built-in hand
    (:func:`~pianohand.hand.shadow.add_distal_coupling`)."""
    prefix = prefix_for(side)
    path = find_menagerie_xml(side, root)
    spec = mujoco.MjSpec.from_file(str(path))
    forearm = spec.body(f"{prefix}forearm")
    if forearm is None:
        raise ModelNotFoundError(f"{path} has no body {prefix}forearm: is it the Shadow Hand E3M5?")
    forearm.quat = [1.0, 0.0, 0.0, 0.0]
    for geom in spec.geoms:
        if geom.contype or geom.conaffinity:
            geom.contype = collision.HAND_CONTYPE
            geom.conaffinity = collision.HAND_CONAFFINITY
    _prefix_assets(spec, prefix)
    add_distal_coupling(spec, side)
    return spec


def _prefix_assets(spec: mujoco.MjSpec, prefix: str) -> None:
    """Give the spec's meshes and materials the side's prefix, and its geoms the new names:
    the left and right files name theirs alike (``f_distal_pst``, ``black``)."""
    meshes = {m.name: prefix + m.name for m in spec.meshes}
    materials = {m.name: prefix + m.name for m in spec.materials}
    for mesh in spec.meshes:
        mesh.name = meshes[mesh.name]
    for material in spec.materials:
        material.name = materials[material.name]
    for geom in spec.geoms:
        geom.meshname = meshes.get(geom.meshname, geom.meshname)
        geom.material = materials.get(geom.material, geom.material)
