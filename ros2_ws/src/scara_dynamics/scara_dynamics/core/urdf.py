"""URDF of the robot, generated from the description (no rclpy).

Joint k's frame is DH frame k-1 (moving with q_k); the fixed part of each DH
transform, F_k = Rz(theta_k) Tz(d_k) Tx(a_k) Rx(alpha_k), is the origin of joint
k+1 on link k (xyz = (a cos theta, a sin theta, d), rpy = (alpha, 0, theta)), and
link k's inertial sits at F_k with its DH-frame centre of mass and inertia.
"""
from __future__ import annotations

import math

import numpy as np
from scara_kinematics.core.description import REVOLUTE, RobotDescription


def _num(value: float) -> str:
    value = float(value)
    return '0' if value == 0.0 else repr(value)  # shortest text that round-trips


def _vec(values) -> str:
    return ' '.join(_num(v) for v in values)


def urdf_text(description: RobotDescription, name: str = 'scara') -> str:
    """The URDF document (a string) of ``description``."""
    d = description
    lines = ['<?xml version="1.0"?>',
             '<!-- Generated from config/scara.yaml by scripts/generate_urdf.py: do not edit. -->',
             f'<robot name="{name}">', f'  <link name="{d.base_frame}"/>']
    parent = d.base_frame
    origin_xyz, origin_rpy = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    for k in range(4):
        theta, dk, a, alpha = d.dh_theta[k], d.dh_d[k], d.dh_a[k], d.dh_alpha[k]
        fixed_xyz = (a * math.cos(theta), a * math.sin(theta), dk)
        fixed_rpy = (alpha, 0.0, theta)
        rotation = np.array([[math.cos(theta), -math.sin(theta) * math.cos(alpha),
                              math.sin(theta) * math.sin(alpha)],
                             [math.sin(theta), math.cos(theta) * math.cos(alpha),
                              -math.cos(theta) * math.sin(alpha)],
                             [0.0, math.sin(alpha), math.cos(alpha)]])
        centre = rotation @ d.com[k] + np.array(fixed_xyz)
        inertia = d.inertia[k]
        link = f'link{k + 1}'
        kind = 'revolute' if d.joint_types[k] == REVOLUTE else 'prismatic'
        lines += [
            f'  <joint name="{d.joint_names[k]}" type="{kind}">',
            f'    <parent link="{parent}"/>', f'    <child link="{link}"/>',
            f'    <origin xyz="{_vec(origin_xyz)}" rpy="{_vec(origin_rpy)}"/>',
            '    <axis xyz="0 0 1"/>',
            f'    <limit lower="{_num(d.lower[k])}" upper="{_num(d.upper[k])}" '
            f'effort="{_num(d.effort_limit[k])}" velocity="{_num(d.velocity_limit[k])}"/>',
            '  </joint>',
            f'  <link name="{link}">', '    <inertial>',
            f'      <origin xyz="{_vec(centre)}" rpy="{_vec(fixed_rpy)}"/>',
            f'      <mass value="{_num(d.mass[k])}"/>',
            f'      <inertia ixx="{_num(inertia[0, 0])}" ixy="{_num(inertia[0, 1])}" '
            f'ixz="{_num(inertia[0, 2])}" iyy="{_num(inertia[1, 1])}" '
            f'iyz="{_num(inertia[1, 2])}" izz="{_num(inertia[2, 2])}"/>',
            '    </inertial>', '  </link>',
        ]
        parent, origin_xyz, origin_rpy = link, fixed_xyz, fixed_rpy
    lines += [f'  <joint name="{d.tool_frame}_joint" type="fixed">',
              f'    <parent link="{parent}"/>', f'    <child link="{d.tool_frame}"/>',
              f'    <origin xyz="{_vec(origin_xyz)}" rpy="{_vec(origin_rpy)}"/>',
              '  </joint>', f'  <link name="{d.tool_frame}"/>', '</robot>', '']
    return '\n'.join(lines)
