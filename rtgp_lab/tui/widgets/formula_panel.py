"""FormulaPanel: a scrolling panel of the selection's equations with the actual numbers
(``formulas.explain`` builds the text for the panel's content size; a new size asks for
it again, since the lobe's plot is drawn to fit)."""

from __future__ import annotations

from textual.message import Message

from rtgp_lab.tui.widgets.text_view import TextView


class FormulaPanel(TextView):
    """The formula text of the selection."""

    class Resized(Message):
        """The panel's size changed: its text is to be drawn for the new size."""

    def on_resize(self) -> None:
        self.post_message(self.Resized())
