"""The 3-D view of a run: /tf, /quad/body and /quad/scene, at no more than 60 Hz of simulated time.

    /tf           foxglove.FrameTransforms  world->base_link, base_link->rotor1..4 (the rotors
                  are bodies spinning at w_i), world->reference (the ghost pose: the reference
                  attitude at (x, y, z_ref))
    /quad/body    btsmc/Body  position, velocity [world, m, m/s], orientation (x, y, z, w),
                  body_rates (p, q, r) [rad/s]
    /quad/scene   foxglove.SceneUpdate  the vehicle (hub, arms, nose, rotor discs with a blade
                  each in the spinning rotor frames) and its translucent ghost in the
                  `reference` frame; frame-locked, lifetime forever; every SCENE_PERIOD_S.
                  A run that flies a position path (references.position) adds two lines in
                  `world`: the reference path (`path`, the whole run's) and the flown path
                  (`flown`, the positions at the 3-D rate so far); its ghost sits at the path's
                  point rather than above the vehicle

Frames carry the run's prefix ('analytic/base_link'); 'world' is shared by every run of a file.
The vehicle is drawn in the plus layout of docs/model.md (rotor 1 on -y, 2 on +x, 3 on +y, 4 on
-x), with sizes from models/quadrotor.xml.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from foxglove.channels import FrameTransformsChannel, SceneUpdateChannel
from foxglove.messages import (
    Color,
    CubePrimitive,
    CylinderPrimitive,
    Duration,
    FrameTransform,
    FrameTransforms,
    LinePrimitive,
    LinePrimitiveLineType,
    Point3,
    Pose,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    Timestamp,
    Vector3,
)

from btsmc.recorders.base import Sample
from btsmc.recorders.mcap.topics import BODY, NS_PER_S, topic_name
from btsmc.rotations import quat_from_euler

SCENE_RATE_HZ = 60.0
"""the 3-D topics (/tf, /quad/body, /quad/scene) at no more than this rate of simulated time [Hz]"""
SCENE_PERIOD_S = 1.0
"""/quad/scene (static geometry, frame-locked, lifetime forever) every this much sim time [s]"""

_HUB_HEIGHT_M = 0.02
_ROTOR_RADIUS_M = 0.1
_ROTOR_SPIN = (-1.0, 1.0, -1.0, 1.0)
"""spin about body z seen from above: rotors 1, 3 clockwise, 2, 4 counter-clockwise"""


def samples_per_3d_tick(sample_period_s: float) -> int:
    """Every how many logged samples the 3-D topics are written (<= SCENE_RATE_HZ)."""
    return max(1, math.ceil(round(1.0 / (SCENE_RATE_HZ * sample_period_s), 9)))


class SceneWriter:
    """Writes one run's 3-D topics; `publish(sample, seq, ns)` on every `every_3d`-th sample.

    Args:
        prefix: the run's topic prefix ('' or '/name'); frame_prefix: 'name/' or ''.
        context: the log's foxglove.Context.
        log_body: the /quad/body channel's raw log call (data, log time [ns], sink id).
        sample_period_s: time between logged samples [s].
        arm_length_m: centre to rotor axis [m].
        position_path: the position path's points [m] (RunInfo.position_path); () for none.
    """

    def __init__(
        self,
        prefix: str,
        frame_prefix: str,
        context: Any,
        log_body: Callable[[bytes, int, Any], Any],
        sample_period_s: float,
        arm_length_m: float,
        position_path: tuple[tuple[float, float, float], ...] = (),
    ) -> None:
        self.frame_prefix = frame_prefix
        self._log_body = log_body
        self._pack_body = BODY.packer().pack
        self._tf = FrameTransformsChannel(f"{prefix}/tf", context=context)
        self._scene = SceneUpdateChannel(topic_name(prefix, "scene"), context=context)
        self.channels = [self._tf, self._scene]
        every_3d = samples_per_3d_tick(sample_period_s)
        self.every_3d = every_3d
        self._dt_3d = every_3d * sample_period_s
        self._every_scene = every_3d * max(1, round(SCENE_PERIOD_S / self._dt_3d))  # on a 3-D tick
        arm = arm_length_m
        self._arm = arm
        self._rotor_xyz = ((0.0, -arm, _HUB_HEIGHT_M), (arm, 0.0, _HUB_HEIGHT_M),
                           (0.0, arm, _HUB_HEIGHT_M), (-arm, 0.0, _HUB_HEIGHT_M))  # fmt: skip
        self._rotor_angle = [0.0, 0.0, 0.0, 0.0]
        # what every 3-D tick names or places the same way, built once
        self._base_frame = self.frame("base_link")
        self._rotor_frames = tuple(self.frame(f"rotor{i + 1}") for i in range(4))
        self._reference_frame = self.frame("reference")
        self._rotor_translations = tuple(Vector3(x=x, y=y, z=z) for x, y, z in self._rotor_xyz)
        self._path = [Point3(x=x, y=y, z=z) for x, y, z in position_path]
        self._flown: list[Point3] = []

    def frame(self, name: str) -> str:
        return name if name == "world" else self.frame_prefix + name

    def publish(self, sample: Sample, seq: int, ns: int) -> None:
        """/tf and /quad/body at <= 60 Hz of simulated time; /quad/scene at SCENE_PERIOD_S."""
        st = sample.state
        sec, nsec = divmod(ns, NS_PER_S)
        self._log_body(
            self._pack_body(
                seq, sec, nsec, 0, *st.position, *st.velocity, *st.quat_xyzw, *st.body_rates
            ),
            ns,
            None,
        )
        stamp = Timestamp(sec, nsec)
        speeds = sample.mix.rotor_speeds
        angles = self._rotor_angle
        base = self._base_frame
        transforms = [
            FrameTransform(
                timestamp=stamp,
                parent_frame_id="world",
                child_frame_id=base,
                translation=Vector3(x=st.position[0], y=st.position[1], z=st.position[2]),
                rotation=Quaternion(
                    x=st.quat_xyzw[0], y=st.quat_xyzw[1], z=st.quat_xyzw[2], w=st.quat_xyzw[3]
                ),
            )
        ]
        for i in range(4):
            angles[i] = math.remainder(
                angles[i] + _ROTOR_SPIN[i] * speeds[i] * self._dt_3d, math.tau
            )
            transforms.append(
                FrameTransform(
                    timestamp=stamp,
                    parent_frame_id=base,
                    child_frame_id=self._rotor_frames[i],
                    translation=self._rotor_translations[i],
                    rotation=Quaternion(
                        x=0.0, y=0.0, z=math.sin(0.5 * angles[i]), w=math.cos(0.5 * angles[i])
                    ),
                )
            )
        rv = sample.ref.value
        qx, qy, qz, qw = quat_from_euler(rv[0], rv[1], rv[2])
        px, py, pz = st.position[0], st.position[1], rv[3]
        if self._path:  # a position path: the ghost at the path's point, the flown path grows
            px, py, pz = sample.position_ref or (px, py, pz)
            self._flown.append(Point3(x=st.position[0], y=st.position[1], z=st.position[2]))
        transforms.append(
            FrameTransform(
                timestamp=stamp,
                parent_frame_id="world",
                child_frame_id=self._reference_frame,
                translation=Vector3(x=px, y=py, z=pz),
                rotation=Quaternion(x=qx, y=qy, z=qz, w=qw),
            )
        )
        self._tf.log(FrameTransforms(transforms=transforms), log_time=ns)
        if seq % self._every_scene != 0:
            return
        entities = [self._vehicle_entity(stamp, base, "vehicle", 1.0)]
        entities += [self._rotor_entity(stamp, i) for i in range(4)]
        entities.append(self._vehicle_entity(stamp, self.frame("reference"), "reference", 0.25))
        if self._path:
            entities.append(_line(stamp, "path", self._path, Color(r=0.5, g=0.7, b=1.0, a=0.8)))
            entities.append(_line(stamp, "flown", self._flown, Color(r=0.8, g=0.3, b=0.1, a=1.0)))
        self._scene.log(SceneUpdate(entities=entities), log_time=ns)

    def _vehicle_entity(
        self, stamp: Timestamp, frame: str, ident: str, alpha: float
    ) -> SceneEntity:
        arm = self._arm
        ghost = alpha < 1.0
        body = Color(r=0.5, g=0.7, b=1.0, a=alpha) if ghost else Color(r=0.8, g=0.3, b=0.1, a=1.0)
        arms = Color(r=0.5, g=0.7, b=1.0, a=alpha) if ghost else Color(r=0.3, g=0.3, b=0.3, a=1.0)
        cubes = [
            CubePrimitive(
                pose=_pose(0.0, 0.0, 0.0), size=Vector3(x=0.12, y=0.12, z=0.04), color=body
            ),
            CubePrimitive(
                pose=_pose(0.0, 0.0, 0.0), size=Vector3(x=2 * arm, y=0.024, z=0.016), color=arms
            ),
            CubePrimitive(
                pose=_pose(0.0, 0.0, 0.0), size=Vector3(x=0.024, y=2 * arm, z=0.016), color=arms
            ),
        ]
        nose = SpherePrimitive(
            pose=_pose(arm, 0.0, _HUB_HEIGHT_M),
            size=Vector3(x=0.03, y=0.03, z=0.03),
            color=Color(r=0.9, g=0.1, b=0.1, a=alpha),
        )
        discs = []
        if ghost:  # the ghost draws its rotor discs itself; the vehicle's spin in rotor frames
            discs = [
                CylinderPrimitive(
                    pose=_pose(*xyz),
                    size=Vector3(x=2 * _ROTOR_RADIUS_M, y=2 * _ROTOR_RADIUS_M, z=0.008),
                    bottom_scale=1.0,
                    top_scale=1.0,
                    color=Color(r=0.5, g=0.7, b=1.0, a=alpha),
                )
                for xyz in self._rotor_xyz
            ]
        return SceneEntity(
            timestamp=stamp,
            frame_id=frame,
            id=ident,
            lifetime=Duration(0, 0),
            frame_locked=True,
            cubes=cubes,
            spheres=[nose],
            cylinders=discs,
        )

    def _rotor_entity(self, stamp: Timestamp, i: int) -> SceneEntity:
        color = (
            Color(r=0.1, g=0.4, b=0.9, a=0.6) if i % 2 == 0 else Color(r=0.9, g=0.2, b=0.2, a=0.6)
        )
        return SceneEntity(
            timestamp=stamp,
            frame_id=self.frame(f"rotor{i + 1}"),
            id=f"rotor{i + 1}",
            lifetime=Duration(0, 0),
            frame_locked=True,
            cylinders=[
                CylinderPrimitive(
                    pose=_pose(0.0, 0.0, 0.0),
                    size=Vector3(x=2 * _ROTOR_RADIUS_M, y=2 * _ROTOR_RADIUS_M, z=0.008),
                    bottom_scale=1.0,
                    top_scale=1.0,
                    color=color,
                )
            ],
            cubes=[
                CubePrimitive(
                    pose=_pose(0.0, 0.0, 0.006),
                    size=Vector3(x=2 * _ROTOR_RADIUS_M, y=0.015, z=0.004),
                    color=Color(r=0.1, g=0.1, b=0.1, a=0.9),
                )
            ],
        )


def _line(stamp: Timestamp, ident: str, points: list[Point3], color: Color) -> SceneEntity:
    """A line strip through `points` [m] in the world frame, lifetime forever (replaced by the
    next one of the same id)."""
    return SceneEntity(
        timestamp=stamp,
        frame_id="world",
        id=ident,
        lifetime=Duration(0, 0),
        frame_locked=False,
        lines=[
            LinePrimitive(
                type=LinePrimitiveLineType.LineStrip,
                pose=_pose(0.0, 0.0, 0.0),
                thickness=2.0,
                scale_invariant=True,
                points=list(points),
                color=color,
            )
        ],
    )


def _pose(x: float, y: float, z: float) -> Pose:
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))
