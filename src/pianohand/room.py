"""The room the piano stands in, for the eye only: a floor, a sky and lights.

Nothing here collides or weighs anything: the floor lies under the keyboard's stand (the
sustain pedal rests on it), the lights are a key light that casts shadows and a softer
fill from the player's side.
"""

from __future__ import annotations

import mujoco

FLOOR_RGB = ((0.32, 0.30, 0.28), (0.26, 0.24, 0.22))
SKY_RGB = ((0.55, 0.62, 0.70), (0.10, 0.11, 0.13))


def add_room(spec: mujoco.MjSpec, floor_z: float) -> None:
    """Add the floor at height ``floor_z`` (m, world), the sky and the lights to ``spec``."""
    for name, kind, builtin, (rgb1, rgb2) in (
        ("floor", mujoco.mjtTexture.mjTEXTURE_2D, mujoco.mjtBuiltin.mjBUILTIN_CHECKER, FLOOR_RGB),
        ("sky", mujoco.mjtTexture.mjTEXTURE_SKYBOX, mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, SKY_RGB),
    ):
        spec.add_texture(name=name, type=kind, builtin=builtin, rgb1=list(rgb1), rgb2=list(rgb2), width=256, height=256)
    floor = spec.add_material(name="floor", texrepeat=[6.0, 6.0], reflectance=0.05)
    floor.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor"
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        pos=[0.0, 0.0, floor_z],
        size=[4.0, 4.0, 0.05],
        material="floor",
        contype=0,
        conaffinity=0,
    )
    spec.worldbody.add_light(
        name="key",
        pos=[0.4, -0.8, 1.6],
        dir=[-0.2, 0.45, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        castshadow=True,
        diffuse=[0.75, 0.72, 0.68],
        specular=[0.2, 0.2, 0.2],
    )
    spec.worldbody.add_light(
        name="fill",
        pos=[-0.6, -1.2, 1.0],
        dir=[0.3, 0.6, -0.6],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        castshadow=False,
        diffuse=[0.35, 0.36, 0.40],
        specular=[0.0, 0.0, 0.0],
    )
    spec.visual.headlight.ambient = [0.25, 0.25, 0.25]
    spec.visual.headlight.diffuse = [0.3, 0.3, 0.3]
