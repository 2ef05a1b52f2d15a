"""The viewer's arm scene (scara_viz.core.arm_scene) draws what Pinocchio's own
MeshcatVisualizer draws, the twin it replaced: the same visuals under the same paths,
the same shapes and colours, and the same placements at any joint position, for the
seed and for an arm of the chain's shapes."""
import numpy as np
import pytest
from conftest import CONFIG, ROOT
from scara_description.arms import arm_file
from scara_description.core.description import load_description
from scara_description.core.urdf import urdf_text
from scara_viz.core.arm_scene import ArmScene, shape

GHOST = [0.35, 0.6, 1.0, 0.35]


class Window:
    """Stands in for meshcat.Visualizer's scene tree: what was set at each path."""

    def __init__(self) -> None:
        self.objects, self.transforms = {}, {}

    def __getitem__(self, path: str) -> 'Node':
        return Node(self, path)


class Node:
    def __init__(self, window: Window, path: str) -> None:
        self.window, self.path = window, path

    def set_object(self, geometry, material=None) -> None:
        self.window.objects[self.path] = (lowered(geometry), lowered(material))

    def set_transform(self, matrix) -> None:
        self.window.transforms[self.path] = np.array(matrix)

    def set_property(self, key, value) -> None:
        pass

    def delete(self) -> None:
        pass


def lowered(item):
    """What Meshcat sends of a geometry or material (its three.js JSON), uuid aside, and
    the geometry's own transform (three.js cylinders stand along y)."""
    if item is None:
        return None
    data = {k: v for k, v in item.lower(None).items() if k != 'uuid'}
    if hasattr(item, 'intrinsic_transform'):
        data['intrinsic'] = np.round(item.intrinsic_transform(), 12).tolist()
    return data


def descriptions():
    return {'seed': load_description(str(CONFIG)),
            'cobra600': load_description(str(CONFIG),
                                         arm_file('cobra600', ROOT / 'config' / 'arms'))}


@pytest.mark.parametrize('arm', ['seed', 'cobra600'])
def test_the_scene_is_the_one_pinocchio_s_visualizer_draws(arm):
    import pinocchio as pin
    from pinocchio.visualize import MeshcatVisualizer

    description = descriptions()[arm]
    urdf = urdf_text(description)
    ours, theirs = Window(), Window()
    arm_scene = ArmScene(ours, urdf, 'scara')
    ghost = ArmScene(ours, urdf, 'reference', rgba=GHOST)
    model = pin.buildModelFromXML(urdf)
    visual = pin.buildGeomFromUrdfString(model, urdf, pin.GeometryType.VISUAL)
    collision = pin.buildGeomFromUrdfString(model, urdf, pin.GeometryType.COLLISION)
    twins = []
    for root, color in (('scara', None), ('reference', GHOST)):
        twin = MeshcatVisualizer(model, collision, visual)
        twin.initViewer(viewer=theirs)
        twin.loadViewerModel(rootNodeName=root, color=color)
        twins.append(twin)
    visuals = {p: o for p, o in theirs.objects.items() if '/visuals/' in p}
    assert len(visuals) == 2 * len(visual.geometryObjects) >= 8
    assert ours.objects == visuals
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = rng.uniform(description.lower, description.upper)
        for scene, twin in zip((arm_scene, ghost), twins):
            scene.display(q)
            twin.display(q)
        for path, matrix in ours.transforms.items():
            assert np.allclose(matrix, theirs.transforms[path], atol=1e-12), path
        assert set(ours.transforms) == set(visuals)


def test_a_cylinder_stands_along_z_and_an_unknown_shape_is_named():
    import coal

    cylinder = shape(coal.Cylinder(0.1, 0.4))
    # three.js's cylinder axis is its y: the intrinsic turn takes it to z, URDF's axis
    assert np.allclose(cylinder.intrinsic_transform() @ [0, 1, 0, 0], [0, 0, 1, 0])
    assert (cylinder.height, cylinder.radiusTop) == (pytest.approx(0.4), pytest.approx(0.1))
    assert shape(coal.Box(0.1, 0.2, 0.3)).lower(None)['depth'] == pytest.approx(0.3)
    with pytest.raises(ValueError, match='Capsule: not a shape the viewer draws'):
        shape(coal.Capsule(0.1, 0.2))
