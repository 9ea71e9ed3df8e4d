"""The one error type of the scene package.

Every message has the same four parts, so a learner (and a test) can find what went wrong:
``"{source}: {path}: expected {expected}, got {got}"``, for example
``"scenes/demo.toml: mesh[1].indices[0][2]: expected an index in [0, 3), got 7"``.
"""

from __future__ import annotations


class SceneError(ValueError):
    """A scene description that cannot be turned into a :class:`~rtgp_lab.scene.model.Scene`.

    Attributes:
        source: the file path, a built-in scene's name, or ``"<dict>"``.
        path: the field path inside the description, e.g. ``mesh[1].indices`` or
            ``state.stencil.func``; ``(top level)`` for the description itself.
        expected: what a valid value would have been.
        got: what was found instead.
    """

    def __init__(self, source: str, path: str, expected: str, got: str) -> None:
        self.source = source
        self.path = path or "(top level)"
        self.expected = expected
        self.got = got
        super().__init__(f"{source}: {self.path}: expected {expected}, got {got}")

    def __reduce__(self) -> tuple[type[SceneError], tuple[str, str, str, str]]:
        # Exceptions pickle through their constructor arguments (multiprocessing, pytest-xdist).
        return (type(self), (self.source, self.path, self.expected, self.got))
