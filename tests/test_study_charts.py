"""Every study's chart in the terminal: ``report`` draws, in characters, each figure the
study's ``chart`` saves as a PNG (``textplot.figure_chart``), and its closing note names the
PNG; with ``--no-figures`` the chart is still drawn and no file is written."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from rtgp_lab.study.figures import report, save_figure
from rtgp_lab.study.textplot import SYMBOLS, figure_chart


def _figure():
    fig, (a, b) = plt.subplots(1, 2)
    a.loglog([1, 10, 100], [1.0, 0.1, 0.01], marker=".", label="rk4")
    a.scatter([3, 30], [0.5, 0.05], label="euler")
    a.axhline(0.2)  # in axes coordinates: not a data series
    a.set(xlabel="evaluations", ylabel="error", title="oscillator")
    b.plot(["near", "mid", "far"], [3.0, 2.0, 1.0], label="trilinear")
    b.set(title="by band")
    return fig


def test_a_figure_in_characters():
    text = figure_chart(_figure(), width=40, height=9)
    first, second = text.split("\n\n")
    assert first.splitlines()[0] == "oscillator" and "error (log)" in first
    assert "evaluations (log)" in first and "1e0.0" in first and "1e-2.0" in first
    grid = [line.split("|", 1)[1] for line in first.splitlines() if "|" in line]
    # rk4's three points on the diagonal: top left, middle, bottom right.
    assert grid[0][0] == SYMBOLS[0] and grid[-1][-1] == SYMBOLS[0]
    assert sum(row.count(SYMBOLS[1]) for row in grid) == 2  # euler's two scatter points
    assert f"{SYMBOLS[0]} rk4" in first and f"{SYMBOLS[1]} euler" in first
    assert second.startswith("by band") and "trilinear" in second  # categories: positions


def _chart(result, out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    return save_figure(_figure(), out / "fake.png")


def test_report_draws_the_chart_and_names_the_png(tmp_path, capsys):
    report({"n": 1}, lambda r: "the table", _chart, tmp_path)
    printed = capsys.readouterr().out
    assert printed.startswith("the table") and "oscillator" in printed and "by band" in printed
    assert f"chart: {tmp_path / 'fake.png'} (PNG)" in printed
    assert (tmp_path / "fake.png").stat().st_size > 1000


def test_no_figures_still_draws_and_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    report({"n": 1}, lambda r: "the table", _chart, None)
    printed = capsys.readouterr().out
    assert "oscillator" in printed and "no PNG written" in printed
    assert list(tmp_path.iterdir()) == []
