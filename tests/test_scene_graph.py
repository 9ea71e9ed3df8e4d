"""The scene graph: CTMs compose parent · child (the notes' o3: CTM = T2 · T4 · T5), meshes
referenced by nodes are instanced once per node, and bad graphs are clear errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rtgp_lab.geometry.transforms import rotate_axis, scale, translate
from rtgp_lab.scene import Node, SceneError
from rtgp_lab.scene.graph import NodeSpec, build_graph, walk, world_from_node
from rtgp_lab.scene.loader import scene_from_dict

TRI = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]


def test_parent_rotation_then_child_translation_is_parent_times_child() -> None:
    """world_from_child = parent_from_node(parent) · parent_from_node(child), not the reverse."""
    d = {
        "mesh": [{"name": "m", "positions": TRI}],
        "node": [
            {"name": "arm", "rotate": [0, 0, 1, 90]},
            {"name": "hand", "parent": "arm", "translate": [2, 0, 0], "mesh": "m"},
        ],
    }
    (draw,) = scene_from_dict(d).meshes
    r = rotate_axis([0, 0, 1], math.pi / 2)
    t = translate([2, 0, 0])
    np.testing.assert_array_equal(draw.world_from_model, r @ t)
    # The hand's origin is moved along x, then the whole arm turns: it ends up on +y.
    np.testing.assert_allclose(draw.world_from_model @ [0, 0, 0, 1], [0, 2, 0, 1], atol=1e-15)
    assert not np.allclose(r @ t, t @ r)


def test_ctm_of_a_deeper_path_and_the_mesh_transform() -> None:
    """The notes' o3: CTM = T2 · T4 · T5, then world_from_model = CTM · mesh transform."""
    t2, t4, t5 = translate([1, 0, 0]), rotate_axis([0, 1, 0], 0.3), scale([1, 2, 3])
    mesh_transform = translate([0, 0, -1])
    d = {
        "mesh": [{"name": "o3", "positions": TRI, "transform": mesh_transform.tolist()}],
        "node": [
            {"name": "n5", "parent": "n4", "transform": t5.tolist(), "mesh": "o3"},
            {"name": "n2", "transform": t2.tolist()},
            {"name": "n4", "parent": "n2", "transform": t4.tolist()},
        ],
    }
    (draw,) = scene_from_dict(d).meshes
    np.testing.assert_array_equal(draw.world_from_model, t2 @ t4 @ t5 @ mesh_transform)
    assert draw.name == "o3@n5"


def test_instancing_and_draw_order() -> None:
    """A mesh is drawn once per referring node (node order); others once, as they are."""
    d = {
        "mesh": [
            {"name": "ground", "positions": TRI},
            {"name": "wheel", "positions": TRI, "scale": 0.5},
            {"name": "body", "positions": TRI},
        ],
        "node": [
            {"name": "car", "translate": [10, 0, 0], "mesh": "body"},
            {"name": "front", "parent": "car", "translate": [1, 0, 0], "mesh": "wheel"},
            {"name": "back", "parent": "car", "translate": [-1, 0, 0], "mesh": "wheel"},
        ],
    }
    draws = scene_from_dict(d).meshes
    assert [m.name for m in draws] == ["ground", "wheel@front", "wheel@back", "body@car"]
    np.testing.assert_array_equal(draws[0].world_from_model, np.eye(4))
    np.testing.assert_array_equal(
        draws[1].world_from_model, translate([10, 0, 0]) @ translate([1, 0, 0]) @ scale(0.5)
    )
    np.testing.assert_array_equal(
        draws[2].world_from_model, translate([10, 0, 0]) @ translate([-1, 0, 0]) @ scale(0.5)
    )
    assert draws[1].positions is draws[2].positions  # instances share their arrays


def test_build_graph_links_children_in_order() -> None:
    specs = [
        NodeSpec("b", parent="a", parent_from_node=translate([0, 1, 0])),
        NodeSpec("a", parent_from_node=translate([1, 0, 0])),
        NodeSpec("c", parent="a", mesh="m"),
        NodeSpec("d", parent="c"),
        NodeSpec("e"),
    ]
    roots = build_graph(specs)
    assert [r.name for r in roots] == ["a", "e"]
    a = roots[0]
    assert isinstance(a, Node) and [c.name for c in a.children] == ["b", "c"]
    assert a.children[1].mesh == "m" and a.children[1].children[0].name == "d"
    assert [node.name for node, _ in walk(roots)] == ["a", "b", "c", "d", "e"]
    ctm = world_from_node(roots)
    np.testing.assert_array_equal(ctm["b"], translate([1, 0, 0]) @ translate([0, 1, 0]))
    np.testing.assert_array_equal(ctm["d"], translate([1, 0, 0]))
    np.testing.assert_array_equal(ctm["e"], np.eye(4))


def test_a_deep_chain_needs_no_recursion() -> None:
    """5000 nested nodes (beyond Python's recursion limit) build and walk."""
    n = 5000
    specs = [NodeSpec(f"n{i}", f"n{i - 1}" if i else None, translate([1, 0, 0])) for i in range(n)]
    ctm = world_from_node(build_graph(specs))
    np.testing.assert_array_equal(ctm[f"n{n - 1}"][:3, 3], [n, 0, 0])


def test_a_long_cycle_is_reported_whole() -> None:
    specs = [NodeSpec("root"), NodeSpec("a", "c"), NodeSpec("b", "a"), NodeSpec("c", "b")]
    with pytest.raises(SceneError) as caught:
        build_graph(specs, source="s.toml")
    assert str(caught.value) == (
        "s.toml: node[1].parent: expected parents that end at a root node, "
        "got the cycle a -> c -> b -> a"
    )
