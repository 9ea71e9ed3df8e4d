"""A mesh's own [mesh.state] (GL state set between draws) over the scene's [state]."""

from __future__ import annotations

import json

import pytest

from rtgp_lab.scene import Scene, SceneError, scene_from_dict, scene_to_dict

TRI = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]


def _scene(mesh_state: dict | None, scene_state: dict | None = None) -> Scene:
    mesh: dict = {"name": "a", "positions": TRI}
    if mesh_state is not None:
        mesh["state"] = mesh_state
    d: dict = {"mesh": [mesh, {"name": "b", "positions": TRI}]}
    if scene_state is not None:
        d["state"] = scene_state
    return scene_from_dict(d)


def test_mesh_state_overrides_only_the_keys_it_sets():
    """draw_state(0) = scene state with the mesh's keys replaced; draw 1 keeps the scene's."""
    s = _scene(
        {"blend": "alpha", "stencil": {"ref": 3}},
        {"cull": "back", "depth_test": "lequal", "stencil": {"enabled": True}},
    )
    a, b = s.draw_state(0), s.draw_state(1)
    assert (a.blend, a.cull, a.depth_test) == ("alpha", "back", "lequal")
    assert (a.stencil.enabled, a.stencil.ref) == (True, 3)
    assert b is s.state and s.meshes[1].state is None


def test_mesh_state_round_trips_through_json():
    s = _scene({"depth_write": False, "cull": "front"}, {"clear_color": [0.1, 0.2, 0.3, 1]})
    back = scene_from_dict(json.loads(json.dumps(scene_to_dict(s))))
    assert back.draw_state(0) == s.draw_state(0)
    assert back.draw_state(1) == s.draw_state(1)
    assert back.state == s.state


@pytest.mark.parametrize(
    ("mesh_state", "fragment"),
    [
        ({"clear_color": [0, 0, 0, 1]}, "mesh[0].state"),
        ({"blend": "multiply"}, "mesh[0].state.blend"),
        ({"stencil": {"func": "sometimes"}}, "mesh[0].state.stencil.func"),
        ("opaque", "mesh[0].state"),
    ],
)
def test_bad_mesh_state_names_the_field(mesh_state, fragment):
    with pytest.raises(SceneError) as info:
        _scene(mesh_state)
    assert fragment in str(info.value)
