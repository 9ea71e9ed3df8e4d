"""One keymap for ``rtgp`` (the debugger), ``rtgp collide`` and ``rtgp physics``: a key means
the same thing in each, and ``?`` lists these keys first.

Each screen binds the keys it uses through ``key()``, which takes the footer's word from
KEYMAP, so the same key cannot be described (or, by review, used) two ways. Keys a screen
does not use stay unbound there; keys of one screen only (``f`` follow, ``t`` texture in the
debugger) are bound the ordinary way.
"""

from __future__ import annotations

from textual.binding import Binding

#: key -> (the footer's word, what it does on every screen that binds it)
KEYMAP: dict[str, tuple[str, str]] = {
    "q": ("quit", "quit, from any screen"),
    "question_mark": ("keys", "this list of keys"),
    "n": ("step", "the next step of the timeline (a unit of work; a world step)"),
    "N": ("back", "the previous step"),
    "g": ("start", "the first step"),
    "G": ("end", "the last step"),
    "right_square_bracket": ("jump ▶", "the next landmark: a stage's table; a contact event"),
    "left_square_bracket": ("◀ jump", "the previous landmark"),
    "slash": ("filter", "find or filter the table's rows"),
    "o": ("overlay", "what the picture shows: a framebuffer overlay; the timeline's bars"),
    "i": ("panel", "the other panel in place of the detail: inspector; counters"),
    "s": ("3D", "a 3D snapshot (pyvista) of the selection"),
    "m": ("maximize", "maximize the focused panel (escape restores)"),
    "y": ("studies", "the speed-versus-accuracy studies: run one, its table and charts"),
}


def key(name: str, action: str, tooltip: str = "", show: bool = True, **kw: object) -> Binding:
    """A Binding of KEYMAP key ``name`` with the keymap's word; ``tooltip``: this screen's
    detail of what it does."""
    word, meaning = KEYMAP[name]
    binding: Binding = Binding(name, action, word, show=show, tooltip=tooltip or meaning, **kw)  # type: ignore[arg-type]
    return binding


def keymap_rows() -> list[tuple[str, str, str]]:
    """(where, keys, what) rows of the shared keymap for the help screen."""
    from rtgp_lab.tui.screens.help_screen import key_display

    return [("every screen", key_display(k), meaning) for k, (_, meaning) in KEYMAP.items()]
