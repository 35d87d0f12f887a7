"""The SAPIEN house: the only module that imports sapien.

It builds the scene once (walls, furniture, articulated cabinets, dynamic objects, the
kinematic robot and the user's avatar) and resets it cheaply between runs. Each frame the
avatar takes the user's head and hand poses; a closing hand grabs the object or handle under it, a
held object follows the hand, and a pulled handle drives the door's joint, so the door angle
comes from PhysX. Without a Vulkan device the same house runs physics-only.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import sapien

from ..core.errors import VirbotError
from ..core.geometry import Point, Pose, quat_look, yaw_quat
from .model import Limb, Part, Placed
from .scene import Scene
from .trajectory import HANDS

_X_TO_Z = (math.sqrt(0.5), 0.0, -math.sqrt(0.5), 0.0)
"""Turns SAPIEN's x-axis cylinders upright."""
_X_TO_MINUS_Z = (math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0)


def render_unavailable() -> str:
    """Why no picture can be taken here ("" when a Vulkan device exists).

    Probes with ``RenderSystem()``: catching a failed ``sapien.Scene()`` and carrying on
    segfaults later in its destructor, the probe does not.
    """
    try:
        sapien.render.RenderSystem()
    except RuntimeError as e:
        return f"no Vulkan rendering device ({e})"
    return ""


def _sp(p: Pose) -> sapien.Pose:
    return sapien.Pose(list(p.p), list(p.q))


def _pose(p: sapien.Pose) -> Pose:
    return Pose(tuple(p.p.tolist()), tuple(p.q.tolist()))


@dataclass(frozen=True)
class Hit:
    """Where a ray met the live geometry."""

    entity: str
    """The SAPIEN entity hit, e.g. ``fridge/handle``."""
    thing: str
    """What it belongs to: a furniture item, an object, robot, floor or wall-N."""
    point: tuple[float, float, float]
    distance: float


@dataclass(frozen=True)
class SimState:
    """The simulation after a step, as plain values."""

    t: float
    head: Pose
    hands: Mapping[str, Pose]
    grips: Mapping[str, float]
    held: Mapping[str, str]
    """hand -> object it holds."""
    handles: Mapping[str, str]
    """hand -> cabinet whose handle it holds."""
    doors: Mapping[str, float]
    """Cabinet -> door angle, radians, read from the joint."""


@dataclass
class _Grip:
    closed: bool = False
    obj: str = ""
    offset: Pose = field(default_factory=Pose)
    door: str = ""


class Sim:
    """The house in SAPIEN; ``reset`` then ``step`` each frame."""

    def __init__(self, scene: Scene, visual: bool | None = None, shader: str = "default",
                 movable: Iterable[str] = ()) -> None:
        """``visual=None`` renders when a Vulkan device exists; False never builds visuals.
        ``movable``: furniture the robot can push elsewhere (a chair): built kinematic, not
        static, so it can be moved and is put back on ``reset``."""
        sapien.set_log_level("off")
        self.scene = scene
        self.moving: dict[str, sapien.Entity] = {}
        """The movable furniture as built (door-less items of ``movable``), by name."""
        reason = render_unavailable() if visual is not False else "rendering was turned off"
        if visual and reason:
            raise VirbotError(f"cannot render: {reason}")
        self.visual = not reason
        self.why_not_visual = reason
        self.shader = shader
        if self.visual:
            sapien.render.set_camera_shader_dir(shader)
            self.sc = sapien.Scene()
        else:
            self.sc = sapien.Scene([sapien.physx.PhysxCpuSystem()])
        self._materials: dict[tuple[float, ...], sapien.render.RenderMaterial] = {}
        self.bodies: dict[str, sapien.physx.PhysxRigidDynamicComponent] = {}
        self.joints: dict[str, sapien.physx.PhysxArticulationJoint] = {}
        self.arts: dict[str, sapien.physx.PhysxArticulation] = {}
        self.handle_links: dict[str, sapien.Entity] = {}
        self.avatar: dict[str, sapien.Entity] = {}
        self.cameras: dict[tuple[str, int, int], sapien.render.RenderCameraComponent] = {}
        self._build(frozenset(movable))
        self.reset()

    # ------------------------------------------------------------------------ building

    def _colour(self, rgb: Sequence[float]) -> sapien.render.RenderMaterial:
        key = tuple(rgb)
        if key not in self._materials:
            self._materials[key] = sapien.render.RenderMaterial(base_color=[*rgb, 1.0], roughness=0.7)
        return self._materials[key]

    def _add(self, b: sapien.ActorBuilder, part: Part, collide: bool = True, at: Pose | None = None) -> None:
        local = (at or Pose()) * Pose.of(part.centre)
        half = [s / 2 for s in part.size]
        if part.shape == "sphere":
            pose = _sp(local)
            if collide:
                b.add_sphere_collision(pose=pose, radius=half[0])
            if self.visual:
                b.add_sphere_visual(pose=pose, radius=half[0], material=self._colour(part.colour))
        elif part.shape == "cylinder":
            pose = _sp(local * Pose.of((0, 0, 0), _X_TO_Z))
            if collide:
                b.add_cylinder_collision(pose=pose, radius=half[0], half_length=half[2])
            if self.visual:
                b.add_cylinder_visual(pose=pose, radius=half[0], half_length=half[2],
                                      material=self._colour(part.colour))
        else:
            pose = _sp(local)
            if collide:
                b.add_box_collision(pose=pose, half_size=half)
            if self.visual:
                b.add_box_visual(pose=pose, half_size=half, material=self._colour(part.colour))

    def _build(self, movable: frozenset[str]) -> None:
        s, sc = self.scene, self.sc
        w, d = s.size
        b = sc.create_actor_builder()
        self._add(b, Part("box", (w / 2, d / 2, -0.05), (w + 2, d + 2, 0.1), s.floor_colour))
        b.build_static(name="floor")
        for i, wall in enumerate(s.walls):
            b = sc.create_actor_builder()
            for x0, y0, x1, y1 in wall.pieces():
                t = s.wall_thickness
                size = (x1 - x0 + t, t, s.wall_height) if y0 == y1 else (t, y1 - y0 + t, s.wall_height)
                self._add(b, Part("box", ((x0 + x1) / 2, (y0 + y1) / 2, s.wall_height / 2), size, s.wall_colour))
            b.build_static(name=f"wall-{i + 1}")
        for f in s.furniture.values():
            self._furniture(f, f.name in movable)
        for o in s.objects.values():
            b = sc.create_actor_builder()
            self._add(b, o.kind.parts[0])
            b.set_initial_pose(_sp(o.pose))
            actor = b.build(name=o.name)
            body = actor.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
            body.mass = o.kind.mass
            self.bodies[o.name] = body
        b = sc.create_actor_builder()
        for part in s.robot.parts:
            self._add(b, part)
        self._add(b, Part("box", s.robot.hand, s.robot.hand_size, s.robot.hand_colour))
        self.robot = b.build_kinematic(name="robot")
        self.limbs: dict[tuple[str, str], tuple[sapien.Entity, Limb]] = {}
        self.figures = {name: self._figure(name) for name in s.start if name in s.people}
        self.faces: dict[str, sapien.Entity] = {}
        if self.visual:
            for expression, parts in s.robot.faces.items():
                b = sc.create_actor_builder()
                for part in parts:
                    self._add(b, part, collide=False)
                self.faces[expression] = b.build_kinematic(name=f"robot/face/{expression}")
            self._build_avatar()
            li = s.lights
            sc.set_ambient_light(list(li.ambient))
            sc.add_directional_light(list(li.sun_direction), list(li.sun_colour), shadow=li.shadow,
                                     position=[w / 2, d / 2, 6], shadow_scale=max(w, d) * 0.8,
                                     shadow_map_size=li.shadow_map)
            for position, colour in li.lamps:
                sc.add_point_light(list(position), list(colour))

    def _furniture(self, f: Placed, movable: bool = False) -> None:
        kind = f.kind
        if kind.door is None:
            b = self.sc.create_actor_builder()
            for part in kind.parts:
                self._add(b, part)
            b.set_initial_pose(_sp(f.pose))
            if movable:  # a door-less item only: a cabinet is an articulation fixed to the floor
                self.moving[f.name] = b.build_kinematic(name=f.name)
            else:
                b.build_static(name=f.name)
            return
        ab = self.sc.create_articulation_builder()
        root = ab.create_link_builder()
        root.set_name(f.name)
        for part in kind.parts:
            self._add(root, part)
        panel, handle = kind.door_parts()
        door = ab.create_link_builder(root)
        door.set_name(f"{f.name}/door")
        self._add(door, panel)
        axis = _X_TO_MINUS_Z if kind.door.side < 0 else _X_TO_Z
        door.set_joint_name(f"{f.name}/hinge")
        door.set_joint_properties("revolute", [[0.0, kind.door.max_angle]],
                                  sapien.Pose(list(kind.hinge_point()), list(axis)), sapien.Pose([0, 0, 0], list(axis)),
                                  friction=0.0, damping=self.scene.physics.hinge_damping)
        grip = ab.create_link_builder(door)
        grip.set_name(f"{f.name}/handle")
        self._add(grip, handle)
        grip.set_joint_name(f"{f.name}/handle-fixed")
        grip.set_joint_properties("fixed", [], sapien.Pose(), sapien.Pose())
        ab.set_initial_pose(_sp(f.pose))
        art = ab.build(fix_root_link=True)
        art.name = f.name
        joint = art.active_joints[0]
        ph = self.scene.physics
        joint.set_drive_property(stiffness=ph.door_stiffness, damping=ph.door_damping, force_limit=ph.door_force)
        self.arts[f.name] = art
        self.joints[f.name] = joint
        self.handle_links[f.name] = next(link.entity for link in art.links if link.name == f"{f.name}/handle")

    def _figure(self, person: str) -> sapien.Entity:
        """Someone who is in the house but not the trajectory's user: their body where the
        scene's start puts them (rays hit them, so pointing at a person works), and each arm
        an entity of its own (``robin/left-arm``) on its shoulder, turned by the gesture."""
        b = self.sc.create_actor_builder()
        figure = self.scene.figure(person)
        for part in figure.body:
            self._add(b, part)
        for limb in figure.limbs:
            arm = self.sc.create_actor_builder()
            for part in limb.parts:
                self._add(arm, part)
            self.limbs[(person, limb.side)] = (arm.build_kinematic(name=f"{person}/{limb.side}-arm"), limb)
        return b.build_kinematic(name=person)

    def _build_avatar(self) -> None:
        """Head (a sphere with dark glasses showing where it looks), two hands and a body,
        visual only: the user's body does not push things, the hands grab by rule."""
        a = self.scene.avatar
        b = self.sc.create_actor_builder()
        b.add_sphere_visual(radius=a.head_radius, material=self._colour(a.skin_colour))
        b.add_box_visual(pose=sapien.Pose([a.head_radius * 0.8, 0, 0.02]), half_size=[0.03, 0.07, 0.02],
                         material=self._colour(a.glasses_colour))
        self.avatar["head"] = b.build_kinematic(name="user/head")
        for hand in HANDS:
            b = self.sc.create_actor_builder()
            self._add(b, Part("box", (0, 0, 0), a.hand_size, a.skin_colour), collide=False)
            self.avatar[hand] = b.build_kinematic(name=f"user/{hand}")
        b = self.sc.create_actor_builder()
        self._add(b, Part("cylinder", (0, 0, 0), (a.body_size[0], a.body_size[0], a.body_size[1]), a.body_colour),
                  collide=False)
        self.avatar["body"] = b.build_kinematic(name="user/body")

    # ------------------------------------------------------------------------ running

    def reset(self, rate_hz: float = 90.0, user: str = "") -> None:
        """Back to the scene's initial state, cheaply (nothing is rebuilt)."""
        self.sc.set_timestep(1.0 / rate_hz)
        self.t = 0.0
        self.user = user
        self.user_head: Pose | None = None
        """The VR user's tracked head, as the last frame gave it."""
        for name, body in self.bodies.items():
            if body.kinematic:
                body.kinematic = False
            body.entity.set_pose(_sp(self.scene.objects[name].pose))
            body.linear_velocity = [0, 0, 0]
            body.angular_velocity = [0, 0, 0]
        for name, entity in self.moving.items():
            entity.set_pose(_sp(self.scene.furniture[name].pose))
        for name, joint in self.joints.items():
            self.arts[name].set_qpos(np.zeros(1))
            self.arts[name].set_qvel(np.zeros(1))
            joint.set_drive_target(0.0)
        self.grips = {h: _Grip() for h in HANDS}
        self.robot_holds = ""
        self.given: dict[str, str] = {}
        """Object -> the person the robot handed it to (it stays in their hands)."""
        self.face = "neutral"
        start = self.scene.start["robot"]
        xy = self.scene.places[start.at].xy
        self.set_robot(xy[0], xy[1], start.yaw)
        under = Pose.of((0.0, 0.0, -10.0))
        for name, figure in self.figures.items():  # the user is the avatar: their figure goes under the floor
            figure.set_pose(_sp(self.scene.figure_pose(name) if name != user else under))
        for (name, _), (arm, limb) in self.limbs.items():
            arm.set_pose(_sp(self.scene.limb_pose(name, limb) if name != user else under))
        for name in self.bodies:
            self.bodies[name].put_to_sleep()

    def set_robot(self, x: float, y: float, yaw: float) -> None:
        self.robot_pose = Pose.of((x, y, 0.0), yaw_quat(yaw))
        self.robot.set_pose(_sp(self.robot_pose))
        self._place_face()

    def set_face(self, expression: str) -> None:
        """Show one of the robot's expressions (neutral, attentive, content, puzzled)."""
        if expression in self.faces:
            self.face = expression
            self._place_face()

    def _place_face(self) -> None:
        away = _sp(Pose.of((0.0, 0.0, -50.0)))  # the other faces wait out of sight
        for expression, entity in self.faces.items():
            entity.set_pose(_sp(self.robot_pose) if expression == self.face else away)

    def step(self, t: float, head: Pose, hands: Mapping[str, Pose], grips: Mapping[str, float]) -> SimState:
        """Drive the avatar to the head and hand poses of time ``t``, let the hands act (a grip
        at or above the avatar's ``grip_closed`` closes it), and advance the physics."""
        self.t = t
        self.user_head = head
        closed_at = self.scene.avatar.grip_closed
        if self.visual:
            self.avatar["head"].set_pose(_sp(head))
            gaze = head.axis(0)
            yaw = math.atan2(gaze[1], gaze[0])
            drop = self.scene.avatar.head_radius + self.scene.avatar.body_size[1] / 2 + 0.1
            back = (head.p[0] - 0.08 * math.cos(yaw), head.p[1] - 0.08 * math.sin(yaw), head.p[2] - drop)
            self.avatar["body"].set_pose(_sp(Pose.of(back, yaw_quat(yaw))))
            for h in HANDS:
                self.avatar[h].set_pose(_sp(hands[h]))
        for h in HANDS:
            g = self.grips[h]
            hand = hands[h]
            closed = grips[h] >= closed_at
            if closed and not g.closed:
                self._close(g, hand)
            elif not closed and g.closed:
                self._open(g)
            g.closed = closed
            if g.obj:
                body = self.bodies[g.obj]
                body.set_kinematic_target(_sp(hand * g.offset))
            elif g.door:
                f = self.scene.furniture[g.door]
                target = min(max(f.door_angle_of(hand.p), 0.0), f.kind.door.max_angle)  # type: ignore[union-attr]
                self.joints[g.door].set_drive_target(target)
        self._carry()
        self.sc.step()
        return SimState(self.t, head, hands, grips,
                        {h: g.obj for h, g in self.grips.items() if g.obj},
                        {h: g.door for h, g in self.grips.items() if g.door},
                        {n: float(a.qpos[0]) for n, a in self.arts.items()})

    def _close(self, g: _Grip, hand: Pose) -> None:
        """A hand closes: on the nearest handle or free object within reach, if any."""
        reach = self.scene.avatar.grab_radius
        best, best_d = "", reach
        for name in self.arts:
            dist = float(np.linalg.norm(self.handle_position(name) - hand.position))
            if dist < best_d:
                best, best_d = name, dist
        held = {x.obj for x in self.grips.values()}
        for name, body in self.bodies.items():
            if name in held:
                continue
            dist = float(np.linalg.norm(np.array(body.entity.pose.p) - hand.position))
            if dist < best_d:
                best, best_d = name, dist
        if best in self.arts:
            g.door = best
        elif best:
            body = self.bodies[best]
            g.obj = best
            g.offset = hand.inverse() * _pose(body.entity.pose)
            body.kinematic = True

    def _open(self, g: _Grip) -> None:
        if g.obj:
            body = self.bodies[g.obj]
            body.kinematic = False
            body.linear_velocity = [0, 0, 0]
            body.angular_velocity = [0, 0, 0]
            body.wake_up()
        if g.door:
            self.joints[g.door].set_drive_target(float(self.arts[g.door].qpos[0]))
        g.obj, g.door = "", ""

    # ------------------------------------------------------------------------ the robot

    def robot_hand(self) -> Pose:
        """The robot's hand in the world: what it holds rides just above it."""
        return self.robot_pose * Pose.of(self.scene.robot.hand)

    def _carry(self) -> None:
        if self.robot_holds:
            above = self.robot_hand() * Pose.of((0.0, 0.0, self.scene.robot.hand_size[2] / 2 + 0.06))
            self.bodies[self.robot_holds].set_kinematic_target(_sp(above))

    def robot_take(self, obj: str, reach: float) -> bool:
        """Grasp ``obj`` if the hand reaches it from where the base stands (no one holds it)."""
        if obj not in self.bodies or obj in {g.obj for g in self.grips.values()} or obj in self.given:
            return False
        p = self.bodies[obj].entity.pose.p
        if math.dist((p[0], p[1]), self.robot_pose.p[:2]) > reach:
            return False
        self.bodies[obj].kinematic = True
        self.robot_holds = obj
        return True

    def robot_take_from(self, obj: str, person: str) -> bool:
        """Take ``obj`` from ``person``'s hands: what the robot handed them, or what the user
        holds (their hand lets go of it and stays closed on nothing until it opens)."""
        if self.given.get(obj) == person:
            del self.given[obj]
        else:
            grip = next((g for g in self.grips.values() if g.obj == obj), None)
            if grip is None or person != self.user:
                return False
            grip.obj = ""
        self.bodies[obj].kinematic = True
        self.robot_holds = obj
        return True

    def robot_release(self, point: Sequence[float]) -> None:
        """Put what the hand holds down with its centre at ``point``; physics settles it."""
        body = self.bodies[self.robot_holds]
        body.kinematic = False
        body.entity.set_pose(_sp(Pose.of(tuple(point))))
        body.linear_velocity = [0, 0, 0]
        body.angular_velocity = [0, 0, 0]
        body.wake_up()
        self.robot_holds = ""

    def robot_give(self, person: str, point: Sequence[float]) -> None:
        """Hand what the robot holds to a person, who keeps it at ``point`` (their hands)."""
        obj = self.robot_holds
        self.bodies[obj].set_kinematic_target(_sp(Pose.of(tuple(point))))
        self.bodies[obj].entity.set_pose(_sp(Pose.of(tuple(point))))
        self.given[obj] = person
        self.robot_holds = ""

    def move_object(self, name: str, point: Sequence[float]) -> None:
        """Put a free object somewhere else (a person tidying up behind the robot's back)."""
        body = self.bodies[name]
        body.entity.set_pose(_sp(Pose.of(tuple(point))))
        body.linear_velocity = [0, 0, 0]
        body.wake_up()

    def move_person(self, person: str, x: float, y: float, yaw: float) -> None:
        """Someone who is not the user walks to a floor point, turned by ``yaw`` radians (a
        person the robot guides, behind it, or one it follows): their figure and arms move
        together, on the floor (someone lying gets up to walk; a sitting figure keeps its shape)."""
        to = Pose.of((x, y, 0.0), yaw_quat(yaw))
        self.figures[person].set_pose(_sp(to))
        for (name, _), (arm, limb) in self.limbs.items():
            if name == person:
                arm.set_pose(_sp(to * limb.shoulder))

    def move_furniture(self, name: str, pose: Pose) -> None:
        """Put a movable furniture item (one of :attr:`moving`) at ``pose``, on the floor: the robot pushing it."""
        self.moving[name].set_pose(_sp(pose))

    def furniture_pose(self, name: str) -> Pose:
        """Where a furniture item stands now: a movable one where it was pushed, else the scene's."""
        return _pose(self.moving[name].pose) if name in self.moving else self.scene.furniture[name].pose

    def set_door(self, cabinet: str, angle: float) -> None:
        """Drive a cabinet's door towards ``angle`` radians (the robot pulling it)."""
        self.joints[cabinet].set_drive_target(angle)

    def idle(self, dt: float) -> None:
        """Advance the physics with the avatar still: the robot acting between user frames."""
        self.t += dt
        self._carry()
        self.sc.step()

    def door_angles(self) -> dict[str, float]:
        return {n: float(a.qpos[0]) for n, a in self.arts.items()}

    # ------------------------------------------------------------------------ reading

    def people_present(self) -> dict[str, np.ndarray]:
        """Each person standing or sitting in the house (not the user): their chest, metres."""
        return {name: _pose(figure.pose).transform(self.scene.chest(name)) for name, figure in self.figures.items()
                if name != self.user}

    def user_xy(self) -> tuple[float, float]:
        """Where the VR user stands: their tracked head over the floor."""
        p = self.user_head.p if self.user_head is not None else (-100.0, -100.0)
        return float(p[0]), float(p[1])

    def person_pose(self, person: str) -> Pose:
        """A person's figure frame as the simulation holds it (on the floor where they stand)."""
        return _pose(self.figures[person].pose)

    def limb_pose(self, person: str, side: str) -> Pose:
        """A person's arm pivot (left or right) as the simulation holds it."""
        return _pose(self.limbs[(person, side)][0].pose)

    def object_pose(self, name: str) -> Pose:
        return _pose(self.bodies[name].entity.pose)

    def object_resting(self, name: str) -> bool:
        """True once a released object has stopped moving."""
        body = self.bodies[name]
        return bool(body.is_sleeping or (np.linalg.norm(body.linear_velocity) < 0.02
                                         and np.linalg.norm(body.angular_velocity) < 0.1))

    def handle_position(self, cabinet: str) -> np.ndarray:
        """The handle's middle in the world, from its link's pose in the simulation."""
        ent = self.handle_links[cabinet]
        centre = self.scene.furniture[cabinet].kind.door_parts()[1].centre
        return _pose(ent.pose).transform(centre)

    def raycast(self, origin: Point, direction: Point, max_dist: float = 20.0) -> Hit | None:
        """The first collision shape along a ray (PhysX scene query on the live geometry)."""
        d = np.asarray(direction, dtype=float)
        d = d / np.linalg.norm(d)
        hit = self.sc.physx_system.raycast(list(map(float, origin)), list(map(float, d)), max_dist)
        if hit is None:
            return None
        name = hit.component.entity.name
        x, y, z = (float(v) for v in hit.position)
        return Hit(name, self.scene.entity_owner(name), (x, y, z), float(hit.distance))

    # ------------------------------------------------------------------------ pictures

    def render(self, camera: str, width: int = 640, height: int = 480) -> np.ndarray:
        """An RGB picture (height x width x 3, uint8) from a named camera of the scene."""
        if not self.visual:
            raise VirbotError(f"cannot render: {self.why_not_visual}")
        cam = self._camera(camera, width, height)
        self.sc.update_render()
        cam.take_picture()
        rgba = cam.get_picture("Color")
        return (np.clip(rgba[..., :3], 0, 1) * 255 + 0.5).astype(np.uint8)

    def _camera(self, name: str, width: int, height: int) -> sapien.render.RenderCameraComponent:
        spec = self.scene.cameras.get(name)
        if spec is None:
            raise VirbotError(f"unknown camera {name!r} (cameras: {', '.join(self.scene.cameras)})")
        key = (name, width, height)
        if key not in self.cameras:
            fwd = np.subtract(spec.look_at, spec.position)
            local = sapien.Pose(list(spec.position), list(quat_look(fwd, spec.up)))
            label = f"camera/{name}/{width}x{height}"
            sapien.render.set_camera_shader_dir(self.shader)
            if spec.mount:
                mount = self.robot if spec.mount == "robot" else self.avatar["head"]
                cam = self.sc.add_mounted_camera(label, mount, local, width, height, spec.fov, 0.05, 40.0)
            else:
                cam = self.sc.add_camera(label, width, height, spec.fov, 0.05, 40.0)
                cam.entity.set_pose(local)
            self.cameras[key] = cam
        return self.cameras[key]
