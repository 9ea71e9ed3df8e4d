"""The debugger's two prompts: ``:`` goes to a thing, ``/`` finds rows by their columns.

    :pixel 320,240    :tri 1280    :vertex 17    :frag 5000    :draw 2    :cv 3
    :piece 12         :sample 40   :clipping  (a stage by its key or its number 1..0)

    /status == clipped
    /depth_pass == false and x > 300
    /plane == near or (t >= 0.5 and not vertex == new)

A find expression compares columns with numbers or words: ``== != < <= > >=``, joined by
``and``, ``or``, ``not`` and parentheses (``and`` binds tighter than ``or``). A column is
named as the table names it (``depth_pass``, ``clip_w``) or by its header when that is one
word (``pass``, ``test``). Words are the names the table shows: ``clipped``, ``near``,
``true`` / ``yes``, ``new``, a mesh or depth function name. The expression is tokenized and
parsed here (no ``eval``) and evaluated as numpy masks over the whole column, so a find over
a million fragments is one pass. Every mistake raises ``QueryError`` with one line naming
what was wrong and what was expected.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


class QueryError(ValueError):
    """A prompt's text could not be understood (the message is one line for the user)."""


# Go to ----------------------------------------------------------------------------------------
#: Words the goto prompt accepts, and the kind of thing each names.
GOTO_KINDS: dict[str, str] = {
    "pixel": "pixel",
    "px": "pixel",
    "tri": "prim",
    "triangle": "prim",
    "prim": "prim",
    "vertex": "vertex",
    "v": "vertex",
    "frag": "frag",
    "fragment": "frag",
    "draw": "draw",
    "cv": "cv",
    "piece": "piece",
    "sample": "sample",
}

GOTO_HELP = "pixel X,Y · tri N · vertex N · frag N · draw N · cv N · piece N · sample N · a stage"


@dataclass(frozen=True)
class Goto:
    """Where a goto prompt leads: a ``kind`` (GOTO_KINDS' values, or ``stage``) and values."""

    kind: str
    values: tuple[int, ...] = ()
    stage: str = ""


def parse_goto(text: str, stages: tuple[str, ...]) -> Goto:
    """``pixel 320,240`` -> Goto("pixel", (320, 240)); ``tri 5`` -> Goto("prim", (5,))."""
    words = text.replace(",", " ").split()
    if not words:
        raise QueryError(f"go to what? {GOTO_HELP}")
    head = words[0].lower()
    if head in stages and len(words) == 1:
        return Goto("stage", stage=head)
    if head.isdigit() and len(words) == 1 and len(head) == 1:
        return Goto("stage", stage=stages[(int(head) - 1) % 10])
    if head not in GOTO_KINDS:
        raise QueryError(f"unknown target {words[0]!r}: {GOTO_HELP}")
    kind = GOTO_KINDS[head]
    want = 2 if kind == "pixel" else 1
    args = words[1:]
    if len(args) != want or not all(re.fullmatch(r"\d+", a) for a in args):
        example = "pixel 320,240" if kind == "pixel" else f"{head} 17"
        got = " ".join(args) or "nothing"
        raise QueryError(
            f"{head} takes {'x,y' if want == 2 else 'one number'} (e.g. {example}), not {got}"
        )
    return Goto(kind, tuple(int(a) for a in args))


# Find -----------------------------------------------------------------------------------------
_TOKEN = re.compile(
    r"\s*(?:(?P<num>-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)|(?P<op>==|!=|<=|>=|<|>|=)"
    r"|(?P<paren>[()])|(?P<word>[A-Za-z_][\w\-]*))"
)

OPS = ("==", "!=", "<", "<=", ">", ">=")

#: (array of the whole column, encode: a word -> the number it stands for in the array)
Resolved = tuple[np.ndarray, Callable[[str], float] | None]
#: A column name -> its values and word encoder (None when there is no such column).
Resolver = Callable[[str], Resolved | None]


@dataclass(frozen=True)
class Compare:
    column: str
    op: str
    value: str | float


@dataclass(frozen=True)
class BoolOp:
    op: str  # "and", "or", "not"
    args: tuple[Node, ...]


Node = Compare | BoolOp


def _tokens(text: str) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            at = len(text) - len(text[pos:].lstrip())
            bad = text[at:][:12]
            raise QueryError(f"cannot read {bad!r} at character {at + 1} of the expression")
        kind = m.lastgroup or ""
        value = m.group(kind)
        if kind == "word" and value.lower() in ("and", "or", "not"):
            kind, value = "bool", value.lower()
        if kind == "op" and value == "=":
            value = "=="
        out.append((kind, value))
        pos = m.end()
    return out


class _Parser:
    """expr := conj ("or" conj)* ; conj := unary ("and" unary)* ;
    unary := "not" unary | "(" expr ")" | column op value"""

    def __init__(self, tokens: list[tuple[str, str]]):
        self.tokens = tokens
        self.k = 0

    def peek(self) -> tuple[str, str]:
        return self.tokens[self.k] if self.k < len(self.tokens) else ("end", "")

    def take(self) -> tuple[str, str]:
        tok = self.peek()
        self.k += 1
        return tok

    def expr(self) -> Node:
        args = [self.conj()]
        while self.peek() == ("bool", "or"):
            self.take()
            args.append(self.conj())
        return args[0] if len(args) == 1 else BoolOp("or", tuple(args))

    def conj(self) -> Node:
        args = [self.unary()]
        while self.peek() == ("bool", "and"):
            self.take()
            args.append(self.unary())
        return args[0] if len(args) == 1 else BoolOp("and", tuple(args))

    def unary(self) -> Node:
        kind, value = self.take()
        if (kind, value) == ("bool", "not"):
            return BoolOp("not", (self.unary(),))
        if (kind, value) == ("paren", "("):
            node = self.expr()
            if self.take() != ("paren", ")"):
                raise QueryError("a '(' is not closed")
            return node
        if kind != "word":
            raise QueryError(f"expected a column name, found {_said(kind, value)}")
        op_kind, op = self.take()
        if op_kind != "op":
            raise QueryError(
                f"expected a comparison (== != < <= > >=) after {value!r}, "
                f"found {_said(op_kind, op)}"
            )
        v_kind, v = self.take()
        if v_kind == "num":
            return Compare(value, op, float(v))
        if v_kind == "word":
            return Compare(value, op, v)
        found = _said(v_kind, v)
        raise QueryError(f"expected a number or a word after {value} {op}, found {found}")


def _said(kind: str, value: str) -> str:
    return "the end of the expression" if kind == "end" else repr(value)


def parse_find(text: str) -> Node:
    """The expression's tree (QueryError naming the first thing that does not fit)."""
    tokens = _tokens(text)
    if not tokens:
        raise QueryError("find what? e.g. status == clipped, or depth_pass == false and x > 300")
    parser = _Parser(tokens)
    node = parser.expr()
    kind, value = parser.peek()
    if kind != "end":
        raise QueryError(f"unexpected {value!r} after a complete comparison (join with and / or)")
    return node


def columns_in(node: Node) -> list[str]:
    if isinstance(node, Compare):
        return [node.column]
    return [c for a in node.args for c in columns_in(a)]


def evaluate(node: Node, resolve: Resolver, columns: list[str]) -> np.ndarray:
    """The rows (a bool mask) where ``node`` holds; ``columns`` lists the names for errors."""
    if isinstance(node, BoolOp):
        masks = [evaluate(a, resolve, columns) for a in node.args]
        if node.op == "not":
            return ~masks[0]
        return np.logical_and.reduce(masks) if node.op == "and" else np.logical_or.reduce(masks)
    found = resolve(node.column)
    if found is None:
        shown = ", ".join(columns[:14]) + (", …" if len(columns) > 14 else "")
        raise QueryError(f"no column {node.column!r} in this table; columns: {shown}")
    values, encode = found
    rhs: float | str = node.value
    if isinstance(rhs, str):
        if values.dtype.kind in "US" or values.dtype == object:
            if node.op not in ("==", "!="):
                raise QueryError(f"{node.column} holds names: compare it with == or !=")
            mask = values.astype(str) == rhs
            return mask if node.op == "==" else ~mask
        word = rhs.lower()
        if values.dtype == bool and word in ("true", "yes", "false", "no"):
            rhs = 1.0 if word in ("true", "yes") else 0.0
        elif encode is not None:
            rhs = encode(word)
        else:
            raise QueryError(f"{node.column} holds numbers: compare it with a number, not {rhs!r}")
    a = values.astype(np.float64) if values.dtype == bool else values
    ops = {
        "==": np.equal,
        "!=": np.not_equal,
        "<": np.less,
        "<=": np.less_equal,
        ">": np.greater,
        ">=": np.greater_equal,
    }
    return np.asarray(ops[node.op](a, rhs), dtype=bool)


def enum_encoder(column: str, names: dict[str, int]) -> Callable[[str], float]:
    """An encoder for a column of codes shown as ``names`` (QueryError listing them)."""

    def encode(word: str) -> float:
        if word in names:
            return float(names[word])
        raise QueryError(f"{column} is one of {', '.join(names)}; not {word!r}")

    return encode
