"""The underwater scene of the replay videos, built with MjSpec around one or more vehicles.

Each vehicle's MJCF is attached into a frame of the scene's world body, so its hull keeps its
free joint at the top level. The scene adds water (fog and a dark-blue gradient skybox of the
same colour at the horizon), a lit seabed plane with a grid texture below the deepest point of
the run, and no shadows: on Mesa's llvmpipe a shadow map made a 640x480 frame 2.2 times
(1024 px) to 6 times (4096 px) slower (docs/rendering.md). The replay sets the state of each
vehicle from a recorded trajectory.
"""

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from auvsim.physics.frames import S3, mujoco_quat_from_euler
from auvsim.vehicles.vehicle import HULL_BODY

# Quality settings: chosen for 30 fps at 640x480 on a CPU (measured in docs/rendering.md).
OFFSAMPLES = 0  # multisampling: 2 samples doubled the frame time on llvmpipe
SHADOWSIZE = 0  # no shadow map; the light does not cast shadows either

WATER_TOP_RGB = (0.10, 0.34, 0.48)  # the skybox towards the surface
WATER_DEEP_RGB = (0.0, 0.04, 0.09)  # the skybox below the horizon
FOG_RGBA = (0.05, 0.19, 0.285, 1.0)  # the skybox colour at the horizon: far things fade into it
SEABED_BELOW_M = 4.0  # the seabed this far below the deepest point of the run
GRID_TILE_M = 2.0  # one checker square of the seabed
FOVY_DEG = 45.0  # vertical field of view of the free camera


@dataclass(frozen=True)
class Fog:
    """Where fog starts and where it is opaque, in metres from the camera."""

    start_m: float
    end_m: float


@dataclass(frozen=True)
class Seabed:
    """A square of seabed: its centre (north, east, m), its depth (m, down) and half its side."""

    center_ne_m: tuple[float, float]
    depth_m: float
    half_size_m: float


@dataclass(frozen=True)
class VehicleJoints:
    """qpos addresses of one vehicle in the scene."""

    free: int
    rudder: int
    stern_plane: int


class Scene:
    """A compiled scene model, its data and the joints of each vehicle in it."""

    def __init__(
        self,
        mjcf_path: Path,
        colors: list[tuple[float, float, float, float]],
        *,
        width: int,
        height: int,
        seabed: Seabed,
        fog: Fog,
        zfar_m: float,
    ):
        spec = _water_spec(width, height, fog, zfar_m)
        _add_seabed(spec, seabed)
        vehicle = mujoco.MjSpec.from_file(str(mjcf_path))
        # Take the vehicle's solver options so that attaching does not warn about conflicts;
        # nothing is simulated here.
        spec.option.timestep = vehicle.option.timestep
        spec.option.integrator = vehicle.option.integrator
        for k, rgba in enumerate(colors):
            copy = vehicle.copy()  # attaching moves the body out of its spec
            hull = copy.body(HULL_BODY)
            for geom in hull.geoms:
                geom.rgba = rgba
            spec.worldbody.add_frame().attach_body(hull, _prefix(k), "")
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.vehicles = [
            VehicleJoints(
                free=int(m.jnt_qposadr[m.body(_prefix(k) + HULL_BODY).jntadr[0]]),
                rudder=int(m.jnt_qposadr[m.joint(_prefix(k) + "rudder").id]),
                stern_plane=int(m.jnt_qposadr[m.joint(_prefix(k) + "stern_plane").id]),
            )
            for k in range(len(colors))
        ]

    def set_vehicle(
        self,
        k: int,
        position_ned_m: np.ndarray,
        euler_rad: np.ndarray,
        rudder_rad: float,
        stern_plane_rad: float,
    ) -> None:
        """Pose vehicle k: NED position, (roll, pitch, heading) and its two hinge angles."""
        j, q = self.vehicles[k], self.data.qpos
        q[j.free : j.free + 3] = S3 @ position_ned_m  # S3 is its own inverse: NED -> NWU
        q[j.free + 3 : j.free + 7] = mujoco_quat_from_euler(*euler_rad)
        q[j.rudder] = rudder_rad
        q[j.stern_plane] = stern_plane_rad

    def forward(self) -> None:
        """Positions of bodies, geoms and lights from qpos: all that rendering reads."""
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)


def _prefix(k: int) -> str:
    return f"v{k}/"


def _water_spec(width: int, height: int, fog: Fog, zfar_m: float) -> mujoco.MjSpec:
    spec = mujoco.MjSpec()
    # With extent 1 m the fog and clipping distances below are in metres (MuJoCo scales
    # them by the extent).
    spec.stat.extent = 1.0
    vis = spec.visual
    vis.global_.offwidth, vis.global_.offheight = width, height
    vis.global_.fovy = FOVY_DEG
    vis.quality.offsamples = OFFSAMPLES
    vis.quality.shadowsize = SHADOWSIZE
    vis.map.fogstart, vis.map.fogend = fog.start_m, fog.end_m
    vis.map.znear, vis.map.zfar = 0.05, zfar_m
    vis.rgba.fog = FOG_RGBA
    vis.headlight.ambient = (0.25, 0.30, 0.33)
    vis.headlight.diffuse = (0.35, 0.40, 0.42)
    vis.headlight.specular = (0.1, 0.1, 0.1)
    spec.add_texture(
        name="water", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=WATER_TOP_RGB, rgb2=WATER_DEEP_RGB, width=64, height=64,
    )  # fmt: skip
    # Sunlight from above, tinted by the water.
    spec.worldbody.add_light(
        name="sun", type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, dir=(0.3, 0.2, -1.0),
        pos=(0.0, 0.0, 10.0), diffuse=(0.55, 0.68, 0.72), specular=(0.2, 0.2, 0.2),
        castshadow=False,
    )  # fmt: skip
    return spec


def _add_seabed(spec: mujoco.MjSpec, seabed: Seabed) -> None:
    spec.add_texture(
        name="seabed", type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, mark=mujoco.mjtMark.mjMARK_EDGE,
        rgb1=(0.36, 0.36, 0.29), rgb2=(0.31, 0.32, 0.26), markrgb=(0.52, 0.54, 0.46),
        width=256, height=256,
    )  # fmt: skip
    # On a plane a uniform texture repeats every 2 / texrepeat metres and the checker holds
    # 2 x 2 squares, so a square is GRID_TILE_M (measured in tests/test_render.py).
    material = spec.add_material(
        name="seabed", texrepeat=(1.0 / GRID_TILE_M, 1.0 / GRID_TILE_M), texuniform=True
    )
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "seabed"
    spec.worldbody.add_geom(
        name="seabed", type=mujoco.mjtGeom.mjGEOM_PLANE, material="seabed",
        size=(seabed.half_size_m, seabed.half_size_m, GRID_TILE_M),
        pos=S3 @ (*seabed.center_ne_m, seabed.depth_m),
        contype=0, conaffinity=0,
    )  # fmt: skip
