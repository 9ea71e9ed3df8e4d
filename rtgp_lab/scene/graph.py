"""The scene graph: a forest of nodes, each with a transform relative to its parent.

The notes' "Scene Graph": a node's Cumulative Transformation Matrix (CTM) is the product of
the transforms on the path from the root down to it, outermost first,

    world_from_node = parent_from_node(root) · ... · parent_from_node(node),

so in the notes' example o3 under T2 and T4 with its own T5 gets CTM = T2 · T4 · T5.

Every node has at most one parent (a tree per root); sharing, the notes' DAG, is expressed
by several nodes referring to the same mesh (instancing). Shapes: parent_from_node and
world_from_node are (4, 4) float64.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np

from rtgp_lab.scene.errors import SceneError


def _identity() -> np.ndarray:
    return np.eye(4)


@dataclass(frozen=True, eq=False)
class Node:
    """One node of the scene graph.

    Attributes:
        name: unique among the nodes of a scene.
        parent_from_node: (4, 4) transform from this node's space to its parent's.
        mesh: name of the mesh drawn at this node (with world_from_model = CTM · the mesh's
            own transform), or None for a pure transform (group) node.
        children: the child nodes, in description order.
    """

    name: str
    parent_from_node: np.ndarray = field(default_factory=_identity)
    mesh: str | None = None
    children: tuple[Node, ...] = ()


@dataclass(frozen=True, eq=False)
class NodeSpec:
    """A node as written in a description: flat, its parent given by name."""

    name: str
    parent: str | None = None
    parent_from_node: np.ndarray = field(default_factory=_identity)
    mesh: str | None = None


def build_graph(specs: Sequence[NodeSpec], source: str = "<dict>") -> tuple[Node, ...]:
    """Link flat node descriptions into trees.

    Args:
        specs: the nodes in description order; ``specs[i]`` is reported as ``node[i]``.
        source: the description's source, for error messages.

    Returns:
        The root nodes (those without a parent) in description order; children keep
        description order too.

    Raises:
        SceneError: a duplicate name, a parent that names no node, or a cycle of parents.
    """
    index: dict[str, int] = {}
    for i, spec in enumerate(specs):
        if spec.name in index:
            raise SceneError(
                source,
                f"node[{i}].name",
                "a name no other node has",
                f"{spec.name!r}, already the name of node[{index[spec.name]}]",
            )
        index[spec.name] = i
    for i, spec in enumerate(specs):
        if spec.parent is not None and spec.parent not in index:
            raise SceneError(
                source,
                f"node[{i}].parent",
                f"the name of a node ({', '.join(index) or 'none'})",
                f"{spec.parent!r}",
            )
    # Follow parents up from every node; coming back to a node on the current path is a cycle.
    depth: dict[str, int] = {}
    for spec in specs:
        path: list[str] = []
        name: str | None = spec.name
        while name is not None and name not in depth:
            if name in path:
                cycle = [*path[path.index(name) :], name]
                raise SceneError(
                    source,
                    f"node[{index[name]}].parent",
                    "parents that end at a root node",
                    f"the cycle {' -> '.join(cycle)}",
                )
            path.append(name)
            name = specs[index[name]].parent
        known = -1 if name is None else depth[name]
        for k, below in enumerate(reversed(path)):
            depth[below] = known + 1 + k
    # Build bottom-up (deepest first) so every child exists before its frozen parent.
    children: dict[str, list[Node]] = {spec.name: [] for spec in specs}
    built: dict[str, Node] = {}
    for spec in sorted(specs, key=lambda s: -depth[s.name]):
        kids = sorted(children[spec.name], key=lambda n: index[n.name])
        node = Node(
            spec.name, np.asarray(spec.parent_from_node, dtype=np.float64), spec.mesh, tuple(kids)
        )
        built[spec.name] = node
        if spec.parent is not None:
            children[spec.parent].append(node)
    return tuple(built[s.name] for s in specs if s.parent is None)


def walk(roots: Sequence[Node]) -> Iterator[tuple[Node, np.ndarray]]:
    """Every node with its CTM, depth first, parents before children, in order.

    Yields:
        (node, world_from_node) with world_from_node = world_from_parent · parent_from_node.
    """
    stack = [(root, np.eye(4)) for root in reversed(roots)]
    while stack:
        node, world_from_parent = stack.pop()
        world_from_node = world_from_parent @ node.parent_from_node
        yield node, world_from_node
        stack.extend((child, world_from_node) for child in reversed(node.children))


def world_from_node(roots: Sequence[Node]) -> dict[str, np.ndarray]:
    """The CTM of every node by name: (4, 4) world_from_node."""
    return {node.name: ctm for node, ctm in walk(roots)}
