"""FormulaPanel: a scrolling panel of the selection's equations with the actual numbers
(``formulas.explain`` builds the text)."""

from __future__ import annotations

from rtgp_lab.tui.widgets.text_view import TextView


class FormulaPanel(TextView):
    """The formula text of the selection."""
