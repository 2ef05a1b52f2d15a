"""URDF of the robot, generated from the description (no rclpy).

Joint k's frame is DH frame k-1 (moving with q_k); the fixed part of each DH
transform, F_k = Rz(theta_k) Tz(d_k) Tx(a_k) Rx(alpha_k), is the origin of joint
k+1 on link k (xyz = (a cos theta, a sin theta, d), rpy = (alpha, 0, theta)), and
link k's inertial sits at F_k with its DH-frame centre of mass and inertia.

Every moving link and the base draw (``<visual>``, the same shapes as
``<collision>``): boxes and cylinders sized from the DH table and the limits, one
material each, each ending where the next joint starts: the rail (base_link) along
z0 over the rail's travel, the carriage (link1) around it, the upper arm (link2) a
column of d2 then a beam of a2 to the elbow, the forearm (link3) a beam of a3 + a4
to the quill, the quill (link4) a rod of its travel ending at the tool (tool0).
"""
from __future__ import annotations

import math

import numpy as np
from .description import RobotDescription

from .robot_tree import tree_joints


def _num(value: float) -> str:
    value = float(value)
    return '0' if value == 0.0 else repr(value)  # shortest text that round-trips


def _vec(values) -> str:
    return ' '.join(_num(v) for v in values)


#: (name, rgba) of the link materials, base to quill.
MATERIALS = (('rail', '0.55 0.57 0.6 1'), ('carriage', '0.2 0.35 0.75 1'),
             ('upper_arm', '0.95 0.55 0.1 1'), ('forearm', '0.25 0.65 0.35 1'),
             ('quill', '0.85 0.85 0.88 1'))
_BEAM = 0.05  # m: width and height of the beams, the rail and the carriage


def _shapes(d: RobotDescription) -> list[list[tuple[str, str, tuple, tuple]]]:
    """Per link (base_link, link1..link4): (geometry element, size text, xyz, rpy)."""
    travel_rail = float(d.upper[0] - d.lower[0])
    travel_quill = float(d.upper[3] - d.lower[3])
    d2, a2 = float(d.dh_d[1]), float(d.dh_a[1])
    forearm = float(d.dh_a[2] + d.dh_a[3])
    zero = (0.0, 0.0, 0.0)
    rail_length = travel_rail + 2 * _BEAM
    return [
        [('box', f'size="{_vec((_BEAM, _BEAM, rail_length))}"',
          (0.0, 0.0, d.lower[0] + travel_rail / 2), zero)],
        [('box', f'size="{_vec((2 * _BEAM, 2 * _BEAM, 2 * _BEAM))}"', zero, zero)],
        [('cylinder', f'radius="{_num(_BEAM / 2)}" length="{_num(d2)}"', (0.0, 0.0, d2 / 2),
          zero),
         ('box', f'size="{_vec((a2, _BEAM, _BEAM))}"', (a2 / 2, 0.0, d2), zero)],
        [('box', f'size="{_vec((forearm, 0.8 * _BEAM, 0.8 * _BEAM))}"', (forearm / 2, 0, 0),
          zero)],
        [('cylinder', f'radius="{_num(_BEAM / 4)}" length="{_num(travel_quill + _BEAM)}"',
          (0.0, 0.0, -(travel_quill + _BEAM) / 2), zero)],
    ]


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
    shapes = _shapes(d)
    lines = ['<?xml version="1.0"?>',
             '<!-- Generated from config/scara.yaml by scripts/generate_urdf.py: do not edit. -->',
             f'<robot name="{name}">']
    lines += [f'  <material name="{m}"><color rgba="{rgba}"/></material>'
              for m, rgba in MATERIALS]
    lines += [f'  <link name="{d.base_frame}">', *_geometry(shapes[0], MATERIALS[0][0]),
              '  </link>']
    joints = tree_joints(d)
    for k, joint in enumerate(joints[:4]):
        theta, alpha = d.dh_theta[k], d.dh_alpha[k]
        fixed_xyz = joints[k + 1].xyz  # the next joint's origin: F_k on this link
        rotation = np.array([[math.cos(theta), -math.sin(theta) * math.cos(alpha),
                              math.sin(theta) * math.sin(alpha)],
                             [math.sin(theta), math.cos(theta) * math.cos(alpha),
                              -math.cos(theta) * math.sin(alpha)],
                             [0.0, math.sin(alpha), math.cos(alpha)]])
        centre = rotation @ d.com[k] + np.array(fixed_xyz)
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
            f'      <origin xyz="{_vec(centre)}" rpy="{_vec(joints[k + 1].rpy)}"/>',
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
