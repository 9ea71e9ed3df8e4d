"""The formula panel's text: styles and a line builder shared by every stage's explanation
(``tui/formulas.py``, ``tui/texture_formulas.py``)."""

from __future__ import annotations

from rich.text import Text

#: Styles: a heading, an equation, the actual numbers, a passing and a failing outcome.
HEAD = "bold"
EQ = "cyan"
NUM = "yellow"
OK = "green"
BAD = "red"


class Lines:
    """A rich Text built line by line; each part is a string or a (string, style) pair.

    ``width`` × ``height`` is the panel's content size, for lines drawn to fit it (the
    lobe's plot).
    """

    def __init__(self, width: int, height: int) -> None:
        self.text = Text()
        self.width, self.height = width, height

    def add(self, *parts: str | tuple[str, str]) -> None:
        """Append one line made of ``parts``."""
        for part in parts:
            if isinstance(part, tuple):
                self.text.append(part[0], style=part[1])
            else:
                self.text.append(part)
        self.text.append("\n")
