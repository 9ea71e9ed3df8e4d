"""SimplifyModel: the simplification screen's state and every text it shows, with no screen.

    m = SimplifyModel(vertices, faces, simplify_recorded(vertices, faces, target), "nut")
    m.step_by(1); m.step_to(0); m.step_to(m.n_collapses)
    m.mesh()              (vertices, faces) at step k: the input after its first k collapses
    m.collapse_table()    one line per collapse around the current one, marked
    m.collapse_text()     collapse k: edge (keep, remove), cost, new position, faces removed
    m.stats_text()        faces and vertices at step k, from the input to the target

Step k is the input mesh with the record's first k collapses applied (0 the input, N the
result). Stepping forward applies collapse k + 1 (``mesh.redo``), stepping back undoes
collapse k (``mesh.undo``), in place on arrays over the input's indices: the mesh at any step
is the one ``mesh.replay`` makes from the first k collapses.
"""

from __future__ import annotations

import numpy as np
from rich.text import Text

from rtgp_lab.mesh.simplify import Simplification, compact, redo, undo

#: Lines of the collapse table shown above and below the current collapse.
TABLE_CONTEXT = 12


def vec(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{float(c):+.5g}" for c in v) + ")"


class SimplifyModel:
    """The step k and the mesh at it (positions, corners and live faces over input indices)."""

    def __init__(
        self, vertices: np.ndarray, faces: np.ndarray, record: Simplification, title: str = "mesh"
    ) -> None:
        self.title = title
        self.record = record
        self.input_vertices = np.array(vertices, dtype=np.float64).reshape(-1, 3)
        self.input_faces = np.array(faces, dtype=np.int64).reshape(-1, 3)
        self.pos = self.input_vertices.copy()
        self.tri = self.input_faces.copy()
        self.alive = np.ones(len(self.tri), dtype=bool)
        self.step = 0
        self.message = ""
        removed = [len(c.faces_removed) for c in record.collapses]
        #: (N + 1,) faces left at every step.
        self.face_counts = len(self.tri) - np.concatenate([[0], np.cumsum(removed)]).astype(
            np.int64
        )

    @property
    def n_collapses(self) -> int:
        return len(self.record.collapses)

    # Moves --------------------------------------------------------------------------------
    def step_by(self, delta: int) -> None:
        self.step_to(self.step + delta)

    def step_to(self, step: int) -> None:
        """Go to step ``step`` (clamped to 0..N), one collapse at a time."""
        clamped = min(max(step, 0), self.n_collapses)
        self.message = (
            "" if clamped == step else ("at the result" if step > clamped else "at the input")
        )
        collapses = self.record.collapses
        while self.step < clamped:
            redo(self.pos, self.tri, self.alive, collapses[self.step])
            self.step += 1
        while self.step > clamped:
            self.step -= 1
            undo(self.pos, self.tri, self.alive, collapses[self.step])

    # The mesh -----------------------------------------------------------------------------
    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """(vertices, faces) at the step: live faces in input order over the vertices they
        use, renumbered in input order (as ``mesh.replay`` compacts them)."""
        s = compact(self.pos, self.tri, self.alive)
        return s.vertices, s.faces

    # Texts --------------------------------------------------------------------------------
    def status(self) -> str:
        text = (
            f"collapse {self.step}/{self.n_collapses} · {self.face_counts[self.step]} faces "
            f"(input {self.face_counts[0]}, result {self.face_counts[-1]})"
        )
        return text + (f" · {self.message}" if self.message else "")

    def collapse_table(self) -> Text:
        """Collapses 1..N around the current one: edge, cost, faces removed, faces after."""
        out = Text()
        out.append(f"  {'k':>5} {'keep':>6} {'remove':>6} {'cost':>11} {'−f':>3} {'faces':>7}\n",
                   style="bold")  # fmt: skip
        mark = "▶ " if self.step == 0 else "  "
        out.append(f"{mark}{0:>5} {'input':>25} {self.face_counts[0]:>11}\n",
                   style="reverse" if self.step == 0 else "")  # fmt: skip
        lo = max(1, self.step - TABLE_CONTEXT)
        hi = min(self.n_collapses, self.step + TABLE_CONTEXT)
        for k in range(lo, hi + 1):
            c = self.record.collapses[k - 1]
            here = k == self.step
            out.append(
                f"{'▶' if here else ' '} {k:>5} {c.keep:>6} {c.remove:>6} {c.cost:11.4e} "
                f"{len(c.faces_removed):>3} {self.face_counts[k]:>7}\n",
                style="reverse" if here else "",
            )
        return out

    def collapse_text(self) -> Text:
        """The collapse that made step k, and the next one."""
        out = Text()
        if self.step == 0:
            out.append("step 0: the input mesh, no collapse applied\n", style="bold")
        else:
            c = self.record.collapses[self.step - 1]
            out.append(f"collapse {self.step} of {self.n_collapses}\n", style="bold")
            out.append(f"edge (v_a, v_b) = ({c.keep}, {c.remove}): v_b merged into v_a\n")
            out.append(f"cost v̄ᵀ (Q_a + Q_b) v̄ = {c.cost:.6e}\n")
            out.append(f"v̄ = {vec(c.position)}   (v_a was {vec(c.keep_before)})\n")
            out.append(f"faces removed: {', '.join(str(f) for f in c.faces_removed)}\n")
            moved = ", ".join(str(f) for f in c.faces_moved[:16])
            more = f" … ({len(c.faces_moved)})" if len(c.faces_moved) > 16 else ""
            out.append(f"faces re-pointed v_b → v_a: {moved}{more}\n")
        if self.step < self.n_collapses:
            nxt = self.record.collapses[self.step]
            out.append(
                f"next: ({nxt.keep}, {nxt.remove}) at cost {nxt.cost:.4e}, "
                f"−{len(nxt.faces_removed)} faces\n",
                style="dim",
            )
        return out

    def stats_text(self) -> str:
        """Faces and vertices at the step (no distance: Hausdorff is the study's job)."""
        vertices, faces = self.mesh()
        removed = self.face_counts[0] - self.face_counts[self.step]
        return (
            f"faces {len(faces)} (−{removed} of {self.face_counts[0]}) · vertices "
            f"{len(vertices)} of {len(self.input_vertices)} · "
            f"{100.0 * len(faces) / max(1, self.face_counts[0]):.1f} % of the faces"
        )
