"""MipChain: every level of the sample's texture at its relative size, labelled.

    ▀▀▀▀▀▀▀▀▀▀▀▀  ▶ 0  64×64  16.0 KiB  read a
    ▀▀▀▀▀▀▀▀▀▀▀▀
    ▀▀▀▀▀▀          1  32×32  4.0 KiB   read b · w 0.53
    ▀▀▀             2  16×16  1.0 KiB
    ...
    Σ 21.3 KiB = 1.333× level 0

Thumbnails come from ``TextureView.chain``; ▶ marks the level shown in the level view,
"read a / b" the levels the sample read (a yellow dot on them: its uv).
"""

from __future__ import annotations

import numpy as np
from rich.segment import Segment
from rich.style import Style
from textual.strip import Strip

from rtgp_lab.tui.texture_view import CENTRE_RGB, TextureView
from rtgp_lab.tui.widgets.level_view import TextureStrips

#: Columns kept for the labels right of the thumbnails.
LABEL_WIDTH = 28
#: Under the total, when there is room: why the chain costs a third more.
NOTE = (
    "",
    "level k: ⌊w/2^k⌋ × ⌊h/2^k⌋ texels, the",
    "box-filtered average of level k − 1;",
    "Σ_k 4^−k = 1 + ¼ + 1/16 + … → 4/3",
)


class MipChain(TextureStrips):
    """The chain of the texture the TextureView shows."""

    def build(self, width: int, height: int) -> list[Strip]:
        view = self.view
        if view is None or height <= 1:
            return []
        strips: list[Strip] = []
        base = self.rich_style
        room = max(width - LABEL_WIDTH, 4)
        thumbs = view.chain(room, height - 1)
        labels = view.memory_lines()
        read = view.levels_read()
        weight = float(view.data.tables["texture_samples"]["weight"][view.row])
        for k, pic in thumbs:
            if k in read:
                self._mark_centre(view, k, pic)
            cells = self._painter.strips(pic)
            tag = f"read {read[k]}" if k in read else ""
            if read.get(k) == "b":
                tag += f", w {weight:.2f}"
            label = f"{'▶' if k == view.level else ' '}{k} {labels[k]}"
            # The tag goes on the thumbnail's second line, or beside a one-line one.
            texts = [label, f"  {tag}"] if len(cells) > 1 else [f"{label} {tag}"]
            style = base + Style(bold=True) if k == view.level else base
            if k in read:
                style = style + Style(color="yellow")
            for r, strip in enumerate(cells):
                text = (texts[r] if r < len(texts) else "")[: width - room - 1]
                pad = Segment(" " * (room - strip.cell_length + 1), base)
                row = Strip([*strip, pad, Segment(text, style)])
                strips.append(row.crop_extend(0, width, base))
        total = Segment(labels[-1][:width].ljust(width), base + Style(bold=True))
        strips.append(Strip([total], width))
        # The note only when it fits whole.
        if width >= max(len(n) for n in NOTE) and len(strips) + len(NOTE) <= height:
            for note in NOTE:
                strips.append(Strip([Segment(note.ljust(width), base + Style(dim=True))]))
        return strips

    def _mark_centre(self, view: TextureView, k: int, pic: np.ndarray) -> None:
        """A dot at the sample's uv (wrapped into the level) on thumbnail ``pic``."""
        fp = view.footprint(k)
        w, h = fp.size
        rows2, cols = pic.shape[:2]
        x = int(np.clip((fp.centre[0] % w) / w * cols, 0, cols - 1))
        y = int(np.clip((1.0 - (fp.centre[1] % h) / h) * rows2, 0, rows2 - 1))
        pic[y, x] = CENTRE_RGB
