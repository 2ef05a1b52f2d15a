"""URDF of the robot, generated from the description (no rclpy).

The joints and links are core.robot_tree's (either DH convention): link k's inertial
sits where DH frame k is on it (F_k in standard DH, the link's own frame in modified),
with its DH-frame centre of mass and inertia.

Every moving link and the base draw (``<visual>``, the same shapes as
``<collision>``): boxes and cylinders sized from the DH table and the limits, one
material each, each ending where the next joint starts: the rail (base_link) along
z0 over the rail's travel, the carriage (link1) around it, the upper arm (link2) a
column of d2 then a beam of a2 to the elbow, the forearm (link3) a beam of a3 + a4
to the quill, the quill (link4) a rod of its travel ending at the tool (tool0). Any
other arm of the class draws from its chain: on each link a beam to where DH frame k's
offset d ends and another on to the next joint (modified DH: along a, then along d), a
rod of its travel on each prismatic joint's link, and a disc under the base.
"""
from __future__ import annotations

import math

import numpy as np
from .description import RobotDescription
from .scara_class import MODIFIED

from .robot_tree import dh_frame_on_link, rotation_rpy, tree_joints


def _num(value: float) -> str:
    value = float(value)
    return '0' if value == 0.0 else repr(value)  # shortest text that round-trips


def _vec(values) -> str:
    return ' '.join(_num(v) for v in values)


#: (name, rgba) of the link materials, base to quill.
MATERIALS = (('rail', '0.55 0.57 0.6 1'), ('carriage', '0.2 0.35 0.75 1'),
             ('upper_arm', '0.95 0.55 0.1 1'), ('forearm', '0.25 0.65 0.35 1'),
             ('quill', '0.85 0.85 0.88 1'))
BEAM = 0.05  # m: width and height of the beams, the rail and the carriage


def _shapes(d: RobotDescription) -> list[list[tuple[str, str, tuple, tuple]]]:
    """Per link (base_link, link1..link4): (geometry element, size text, xyz, rpy)."""
    travel_rail = float(d.upper[0] - d.lower[0])
    travel_quill = float(d.upper[3] - d.lower[3])
    d2, a2 = float(d.dh_d[1]), float(d.dh_a[1])
    forearm = float(d.dh_a[2] + d.dh_a[3])
    zero = (0.0, 0.0, 0.0)
    rail_length = travel_rail + 2 * BEAM
    return [
        [('box', f'size="{_vec((BEAM, BEAM, rail_length))}"',
          (0.0, 0.0, d.lower[0] + travel_rail / 2), zero)],
        [('box', f'size="{_vec((2 * BEAM, 2 * BEAM, 2 * BEAM))}"', zero, zero)],
        [('cylinder', f'radius="{_num(BEAM / 2)}" length="{_num(d2)}"', (0.0, 0.0, d2 / 2),
          zero),
         ('box', f'size="{_vec((a2, BEAM, BEAM))}"', (a2 / 2, 0.0, d2), zero)],
        [('box', f'size="{_vec((forearm, 0.8 * BEAM, 0.8 * BEAM))}"', (forearm / 2, 0, 0),
          zero)],
        [('cylinder', f'radius="{_num(BEAM / 4)}" length="{_num(travel_quill + BEAM)}"',
          (0.0, 0.0, -(travel_quill + BEAM) / 2), zero)],
    ]


def _beam(start, end, width: float):
    """A box of ``width`` from ``start`` to ``end`` (link frame): (geometry, size, xyz, rpy),
    or None when they meet."""
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    along = end - start
    length = float(np.linalg.norm(along))
    if length < 1e-9:
        return None
    z = along / length
    x = np.cross([0.0, 1.0, 0.0], z) if abs(z[1]) < 0.9 else np.cross(z, [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    rotation = np.column_stack([x, np.cross(z, x), z])
    return ('box', f'size="{_vec((width, width, length))}"', tuple((start + end) / 2),
            rotation_rpy(rotation))


def _chain_shapes(d: RobotDescription) -> list[list[tuple[str, str, tuple, tuple]]]:
    """Per link (base_link, link1..link4) of any arm: beams along the chain (see above)."""
    modified = d.dh_convention == MODIFIED
    shapes = [[('cylinder', f'radius="{_num(2 * BEAM)}" length="{_num(BEAM / 2)}"',
                (0.0, 0.0, -BEAM / 4), (0.0, 0.0, 0.0))]]
    for k in range(4):
        link = []
        if modified:  # the next joint's origin B_{k+1}: along a_k, then along the rotated d
            if k < 3:
                a, alpha, dk = (float(d.dh_a[k + 1]), float(d.dh_alpha[k + 1]),
                                float(d.dh_d[k + 1]))
                corner = (a, 0.0, 0.0)
                end = (a, -math.sin(alpha) * dk, math.cos(alpha) * dk)
            else:
                corner = end = (0.0, 0.0, 0.0)
        else:  # F_k: along d, then along a
            theta, dk, a = float(d.dh_theta[k]), float(d.dh_d[k]), float(d.dh_a[k])
            corner = (0.0, 0.0, dk)
            end = (a * math.cos(theta), a * math.sin(theta), dk)
        width = BEAM * (1.0 - 0.15 * k)
        for start, stop in (((0.0, 0.0, 0.0), corner), (corner, end)):
            beam = _beam(start, stop, width)
            if beam is not None:
                link.append(beam)
        if d.joint_types[k] != 'revolute':  # the rod it slides on: its travel behind it
            travel = float(d.upper[k] - d.lower[k]) + BEAM
            link.append(('cylinder', f'radius="{_num(width / 3)}" length="{_num(travel)}"',
                         (0.0, 0.0, -travel / 2), (0.0, 0.0, 0.0)))
        if not link:
            link.append(('sphere', f'radius="{_num(width / 2)}"', (0.0, 0.0, 0.0),
                         (0.0, 0.0, 0.0)))
        shapes.append(link)
    return shapes


def _geometry(shapes, material: str) -> list[str]:
    lines = []
    for tag in ('visual', 'collision'):
        for geometry, size, xyz, rpy in shapes:
            lines += [f'    <{tag}>', f'      <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>',
                      f'      <geometry><{geometry} {size}/></geometry>']
            if tag == 'visual':
                lines.append(f'      <material name="{material}"/>')
            lines.append(f'    </{tag}>')
    return lines


def urdf_text(description: RobotDescription, name: str = 'scara') -> str:
    """The URDF document (a string) of ``description``."""
    d = description
    shapes = _shapes(d) if d.seed_shaped else _chain_shapes(d)
    lines = ['<?xml version="1.0"?>',
             '<!-- Generated from config/scara.yaml by scripts/generate_urdf.py: do not edit. -->',
             f'<robot name="{name}">']
    lines += [f'  <material name="{m}"><color rgba="{rgba}"/></material>'
              for m, rgba in MATERIALS]
    lines += [f'  <link name="{d.base_frame}">', *_geometry(shapes[0], MATERIALS[0][0]),
              '  </link>']
    joints = tree_joints(d)
    for k, joint in enumerate(joints[:4]):
        frame = dh_frame_on_link(d, k)  # DH frame k on this link
        centre = frame[:3, :3] @ d.com[k] + frame[:3, 3]
        frame_rpy = rotation_rpy(frame[:3, :3])
        inertia = d.inertia[k]
        lines += [
            f'  <joint name="{joint.name}" type="{joint.kind}">',
            f'    <parent link="{joint.parent}"/>', f'    <child link="{joint.child}"/>',
            f'    <origin xyz="{_vec(joint.xyz)}" rpy="{_vec(joint.rpy)}"/>',
            '    <axis xyz="0 0 1"/>',
            f'    <limit lower="{_num(d.lower[k])}" upper="{_num(d.upper[k])}" '
            f'effort="{_num(d.effort_limit[k])}" velocity="{_num(d.velocity_limit[k])}"/>',
            '  </joint>',
            f'  <link name="{joint.child}">', '    <inertial>',
            f'      <origin xyz="{_vec(centre)}" rpy="{_vec(frame_rpy)}"/>',
            f'      <mass value="{_num(d.mass[k])}"/>',
            f'      <inertia ixx="{_num(inertia[0, 0])}" ixy="{_num(inertia[0, 1])}" '
            f'ixz="{_num(inertia[0, 2])}" iyy="{_num(inertia[1, 1])}" '
            f'iyz="{_num(inertia[1, 2])}" izz="{_num(inertia[2, 2])}"/>',
            '    </inertial>', *_geometry(shapes[k + 1], MATERIALS[k + 1][0]), '  </link>',
        ]
    tool = joints[4]
    lines += [f'  <joint name="{tool.name}" type="fixed">',
              f'    <parent link="{tool.parent}"/>', f'    <child link="{tool.child}"/>',
              f'    <origin xyz="{_vec(tool.xyz)}" rpy="{_vec(tool.rpy)}"/>',
              '  </joint>', f'  <link name="{tool.child}"/>', '</robot>', '']
    return '\n'.join(lines)
