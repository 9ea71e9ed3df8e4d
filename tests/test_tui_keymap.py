"""One keymap for rtgp and rtgp collide (tui/keymap.py): a key the two screens share is
described the same way in both footers, each screen's own keys do not reuse a shared key,
and ``?`` lists the shared keys first."""

from __future__ import annotations

from textual.binding import Binding

from rtgp_lab.tui.app import DebuggerApp
from rtgp_lab.tui.collision.app import CollisionApp
from rtgp_lab.tui.keymap import KEYMAP, keymap_rows


def _keys(bindings) -> dict[str, Binding]:
    out = {}
    for b in bindings:
        assert isinstance(b, Binding)
        for k in b.key.split(","):
            out[k.strip()] = b
    return out


def test_shared_keys_mean_the_same_on_both_screens():
    rtgp, collide = _keys(DebuggerApp.BINDINGS), _keys(CollisionApp.BINDINGS)
    for keys in (rtgp, collide):
        for k, b in keys.items():
            if k in KEYMAP:
                assert b.description == KEYMAP[k][0], (k, b.description)
    # The keys both screens bind are all in the keymap (f, t, c and the arrows used to mean
    # different things in the two).
    assert set(rtgp) & set(collide) <= set(KEYMAP) | {"escape"}
    for k in ("f", "t", "c", "right", "left"):
        assert k not in collide, k


def test_help_lists_the_shared_keymap_first():
    rows = keymap_rows()
    assert [what for _, _, what in rows] == [meaning for _, meaning in KEYMAP.values()]
    assert DebuggerApp().key_rows()[: len(rows)] == rows
