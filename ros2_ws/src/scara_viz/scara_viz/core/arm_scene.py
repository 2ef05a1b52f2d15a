"""The arm's URDF visuals in a Meshcat scene, placed at a joint position by Pinocchio.

What the viewer needs of Pinocchio's MeshcatVisualizer, without importing
``pinocchio.visualize``: that package imports every visualizer it has (viser's pulls in
trimesh and scipy), about 0.7 s of CPU at each viewer's start here, for three shapes.
The suite's URDF (scara_description.core.urdf) draws boxes, cylinders and spheres: each
visual is one Meshcat object under ``ROOT/visuals/NAME``, as MeshcatVisualizer names it,
coloured by its URDF material (or one colour for all: the reference's ghost), and
``display(q)`` sets each one's placement from Pinocchio's forward kinematics. Any other
shape is refused by name. No rclpy here.
"""
from __future__ import annotations

import meshcat.geometry as g
import numpy as np
import pinocchio as pin

#: three.js draws a cylinder along its y axis, URDF (and coal) along z: a quarter turn
#: about x takes y to z.
_Y_TO_Z = np.array([[1.0, 0.0, 0.0, 0.0],
                    [0.0, 0.0, -1.0, 0.0],
                    [0.0, 1.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0, 1.0]])


class _ZCylinder(g.Cylinder):
    """A cylinder along z, as URDF gives it."""

    def intrinsic_transform(self) -> np.ndarray:
        return _Y_TO_Z


def shape(geometry) -> g.Geometry:
    """The Meshcat geometry of one of Pinocchio's shapes (coal's Box, Cylinder or Sphere,
    known by name: coal comes with Pinocchio, not as a dependency of its own)."""
    kind = type(geometry).__name__
    if kind == 'Box':
        return g.Box([float(v) for v in 2.0 * geometry.halfSide])
    if kind == 'Cylinder':
        return _ZCylinder(2.0 * geometry.halfLength, geometry.radius)
    if kind == 'Sphere':
        return g.Sphere(geometry.radius)
    raise ValueError(f'{kind}: not a shape the viewer draws (box, cylinder, sphere)')


def material(rgba) -> g.MeshPhongMaterial:
    """A Phong material of colour ``rgba`` (0..1 each), translucent below an alpha of 1."""
    r, gr, b, a = (float(v) for v in rgba)
    options = {'transparent': True, 'opacity': a} if a != 1.0 else {}
    return g.MeshPhongMaterial(color=int(r * 255) * 65536 + int(gr * 255) * 256
                               + int(b * 255), **options)


class ArmScene:
    """One arm drawn under ``root`` of a Meshcat window (``meshcat.Visualizer``, or
    anything indexed by path the same way), from its URDF text."""

    def __init__(self, window, urdf: str, root: str, rgba=None) -> None:
        self.model = pin.buildModelFromXML(urdf)
        self.data = self.model.createData()
        self.visuals = pin.buildGeomFromUrdfString(self.model, urdf, pin.GeometryType.VISUAL)
        self.placed = pin.GeometryData(self.visuals)
        self.nodes = []
        for visual in self.visuals.geometryObjects:
            node = window[f'{root}/visuals/{visual.name}']
            node.set_object(shape(visual.geometry),
                            material(visual.meshColor if rgba is None else rgba))
            self.nodes.append(node)

    def placements(self, q) -> list[np.ndarray]:
        """Each visual's 4x4 placement in the arm's base frame at joint position ``q``."""
        pin.forwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        pin.updateGeometryPlacements(self.model, self.data, self.visuals, self.placed)
        return [placement.homogeneous for placement in self.placed.oMg]

    def display(self, q) -> None:
        """Draw the arm at ``q``."""
        for node, placement in zip(self.nodes, self.placements(q)):
            node.set_transform(placement)
