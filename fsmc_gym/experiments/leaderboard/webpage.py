"""``leaderboard.html``: the board as one self-contained web page that works offline.

It opens with the verdict: the overall ranking in a compact table (:data:`COMPACT`: about eight
columns, no sideways scroll) and its Pareto plot. What the columns mean and how the score is computed
(the paragraphs of ``leaderboard.md``: :func:`.report.introduction`), every other column and the rank
against the chattering weight are behind toggles (``<details>``), as is each scenario's full table. The
tables are sortable (a click on a header sorts by it, numbers as numbers, cells without a value last; a
second click reverses: a small inline script, no library) and hold the cells of ``leaderboard.md``
(:data:`.report.BOARD_COLUMNS`, :func:`.report.weight_columns`, :func:`.seeds.run_columns`).

The plots are inline SVG (:mod:`.svg`): RMSE against the chattering measure floored at the resolution,
with their 95 % intervals, the front joined per scenario, one colour per agent (:mod:`.colours`);
hovering a point shows its values. The page loads nothing, neither from the network nor from its
folder: no script, style sheet, image or link to another file (the folder's other files are named at
its foot, as text). A full board's page is a few hundred kilobytes and needs no extra.

The module is named ``webpage`` (not ``html``) so that it never hides the standard library's ``html``.
"""

from __future__ import annotations

import html
import json
import math
import re
from pathlib import Path
from typing import Any, Mapping, Sequence

from fsmc_gym.experiments.leaderboard.cells import atomic_write_bytes
from fsmc_gym.experiments.leaderboard.colours import agent_colours
from fsmc_gym.experiments.leaderboard.ablations import ABLATION_COLUMNS, ABLATIONS_INTRO, ablation_entries, ranked_rows
from fsmc_gym.experiments.leaderboard.columns import BoardColumn
from fsmc_gym.experiments.leaderboard.config import LeaderboardConfig
from fsmc_gym.experiments.leaderboard.crossings import CROSSING_COLUMNS, crossing_sentence, crossing_weights
from fsmc_gym.experiments.leaderboard.multiplicity import COMPARISON_COLUMNS, COMPARISONS_INTRO, board_comparisons, \
    comparisons_sentence
from fsmc_gym.experiments.leaderboard.redundancy import participation, participation_sentence
from fsmc_gym.experiments.leaderboard.report import (WEIGHT_TABLE_INTRO, board_columns, introduction, table_title,
                                                     weight_columns, weight_entries)
from fsmc_gym.experiments.leaderboard.classes import CLASSES_INTRO, FRONT_COLUMNS, class_fronts, fronts_sentence
from fsmc_gym.experiments.leaderboard.sensing import SENSING_INTRO, sensing_columns, sensing_entries, \
    sensing_sentence
from fsmc_gym.experiments.leaderboard.sensitivity import SENSITIVITY_COLUMNS, SENSITIVITY_INTRO, \
    dependence_sentence, first_rank_dependence, sensitivity_entries
from fsmc_gym.experiments.leaderboard.seeds import run_columns, runs_note, runs_sections
from fsmc_gym.experiments.leaderboard.svg import pareto_svg

__all__ = ["COMPACT", "PAGE_NAME", "compact_columns", "page", "write_page"]

PAGE_NAME = "leaderboard.html"

COMPACT = ("rank", "agent", "score", "95 % CI", "rank 90 %", "to next", "RMSE", "HF torque", "Pareto")
"""The headers of the compact tables the page opens with (the overall one has all nine; a scenario's the
six that are not the bootstrap's); every column is in the full table behind its toggle."""

SORT_SCRIPT = """
document.querySelectorAll("table.board").forEach(function (table) {
  var headers = table.tHead.rows[0].cells;
  Array.prototype.forEach.call(headers, function (th, col) {
    th.addEventListener("click", function () {
      var dir = th.getAttribute("aria-sort") === "ascending" ? -1 : 1;
      Array.prototype.forEach.call(headers, function (h) { h.removeAttribute("aria-sort"); });
      th.setAttribute("aria-sort", dir === 1 ? "ascending" : "descending");
      var numeric = th.dataset.type === "number", body = table.tBodies[0];
      var rows = Array.prototype.slice.call(body.rows);
      function key(row) {
        var v = row.cells[col].dataset.sort;
        return numeric ? (v === "" ? NaN : parseFloat(v)) : v;
      }
      rows.sort(function (a, b) {
        var x = key(a), y = key(b);
        if (!numeric) { return dir * x.localeCompare(y); }
        if (isNaN(x) || isNaN(y)) { return isNaN(x) - isNaN(y); }  // no value: last either way
        return dir * (x - y);
      });
      rows.forEach(function (row) { body.appendChild(row); });
    });
  });
});
"""

STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 90em; padding: 0 1em; color: #222; }
table.board { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.85em; }
table.board th, table.board td { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: right; }
table.board td:nth-child(2), table.board th:nth-child(2) { text-align: left; }
table.board th { background: #f2f2f2; cursor: pointer; user-select: none; }
table.board th[aria-sort=ascending]::after { content: " \\25B2"; }
table.board th[aria-sort=descending]::after { content: " \\25BC"; }
table.board th .unit { font-weight: normal; color: #666; }
p.note { color: #555; font-size: 0.9em; max-width: 70em; }
nav { display: flex; flex-wrap: wrap; gap: 0.2em 0.8em; }  /* 19 scenarios wrap: no sideways scroll */
details { margin: 0.4em 0 1em; }
details > summary { cursor: pointer; color: #1f4e99; }
.wide { overflow-x: auto; }
svg.pareto { max-width: 100%; height: auto; display: block; }
svg.pareto g.agent:hover circle { stroke-width: 4; }
footer { margin-top: 2em; color: #555; font-size: 0.9em; }
"""


def _inline_markdown(text: str) -> str:
    """The markdown of the board's paragraphs as HTML: escaped, ``**bold**``, ```code```, line breaks."""
    out = html.escape(text, quote=False)
    out = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", out)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    return out.replace("\n", "<br>\n")


def _sort_attr(key: Any) -> str:
    if key is None or (isinstance(key, float) and not math.isfinite(key)):
        return ""
    return repr(float(key)) if isinstance(key, (int, float)) and not isinstance(key, bool) else str(key)


def _column_type(column: BoardColumn, entries: Sequence[dict]) -> str:
    keys = [column.key(e) for e in entries]
    numeric = all(k is None or (isinstance(k, (int, float)) and not isinstance(k, bool)) for k in keys)
    return "number" if numeric else "text"


def sortable_table(columns: Sequence[BoardColumn], entries: Sequence[dict], classes: str = "board") -> str:
    """A ``<table class="board">`` of ``entries`` by ``columns``; each cell carries its sort key
    (``data-sort``), each header its type; ``classes``: the table's classes (``board`` among them: the sort
    script sorts those)."""
    head = []
    for c in columns:
        unit = f'<br><span class="unit">[{html.escape(c.unit)}]</span>' if c.unit else ""
        head.append(f'<th data-type="{_column_type(c, entries)}">{html.escape(c.header)}{unit}</th>')
    body = []
    for e in entries:
        cells = []
        for c in columns:
            text, key = c.cell(e)
            cells.append(f'<td data-sort="{html.escape(_sort_attr(key))}">{html.escape(text)}</td>')
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (f'<table class="{classes}">\n<thead><tr>' + "".join(head) + "</tr></thead>\n<tbody>\n"
            + "\n".join(body) + "\n</tbody>\n</table>")


def _anchor(scenario: str) -> str:
    return "scenario-" + re.sub(r"[^A-Za-z0-9_-]", "-", scenario)


def _runs_anchor(kind) -> str:
    """``learned-seeds`` / ``tuning-studies``: the page's anchor of a :class:`.seeds.RunKind`'s section."""
    return kind.json_key.replace("_", "-")


def compact_columns(scenario: str) -> tuple[BoardColumn, ...]:
    """The columns of a compact table (:data:`COMPACT`) of ``scenario`` (``"all"``: the overall one)."""
    return tuple(c for c in board_columns(scenario) if c.header in COMPACT)


def _details(summary: str, body: str, open_: bool = False) -> str:
    return f"<details{' open' if open_ else ''}><summary>{html.escape(summary)}</summary>\n{body}\n</details>"


def _table_section(cfg: LeaderboardConfig, entries: Sequence[dict], scenario: str, colours: dict) -> list[str]:
    """A table's part of the page: its compact table, its plot, its full table behind a toggle."""
    full = board_columns(scenario)
    title = (f"{cfg.split} scenarios: tracking against chattering (the mean of the scenario means)"
             if scenario == "all" else f"{scenario}: tracking against chattering (hollow: dominated)")
    return [sortable_table(compact_columns(scenario), entries, classes="board compact"),
            pareto_svg(entries, colours, title, scenario != "all", cfg.cutoff_hz),
            _details(f"all {len(full)} columns", '<div class="wide">'
                     + sortable_table(full, entries, classes="board full") + "</div>")]


FOOTER = ("This page is self-contained: it loads nothing, from the network or from its folder. The folder it "
          "was written into also holds leaderboard.md (the same tables), leaderboard.json (everything, for "
          "programs), leaderboard.csv (the rows), the PNG figures (with the plots extra) and cells/ (one file "
          "per episode: its row and, for the first seed, its arrays t, error and torque as .npz).")


def _sensitivity_section(table: Sequence[dict]) -> list[str]:
    """The leave-one-scenario-out reading (:mod:`.sensitivity`): its sentence shown, its table folded."""
    dependence = first_rank_dependence(table)
    if dependence is None:
        return []
    return [f"<p>{_inline_markdown(dependence_sentence(dependence))}</p>",
            _details("The rank with one scenario left out", f"<p>{_inline_markdown(SENSITIVITY_INTRO)}</p>"
                     + sortable_table(SENSITIVITY_COLUMNS, sensitivity_entries(dependence), classes="board"))]


def _sensing_section(cfg: LeaderboardConfig, table: Sequence[dict]) -> list[str]:
    """Who keeps its rank with the sensing scenarios (:mod:`.sensing`): its sentence shown, its table folded."""
    entries = sensing_entries(table, cfg.sensing)
    if not entries:
        return []
    return [f"<p>{_inline_markdown(sensing_sentence(entries))}</p>",
            _details("The rank with and without the sensing scenarios", f"<p>{_inline_markdown(SENSING_INTRO)}</p>"
                     + sortable_table(sensing_columns(list(entries[0]["rank_on"])), entries, classes="board"))]


def _fronts_section(cfg: LeaderboardConfig, table: Sequence[dict]) -> list[str]:
    """The Pareto front per scenario class (:mod:`.classes`): its sentence shown, its table folded."""
    fronts = class_fronts(table, cfg.classes, cfg.chattering_weight)
    if not fronts:
        return []
    return [f"<p>{_inline_markdown(fronts_sentence(fronts))}</p>",
            _details("The Pareto front per scenario class", f"<p>{_inline_markdown(CLASSES_INTRO)}</p>"
                     + sortable_table(FRONT_COLUMNS, fronts, classes="board"))]


def _crossings_html(cfg: LeaderboardConfig, table: Sequence[dict]) -> str:
    """The exact weights where adjacent agents swap (:mod:`.crossings`), under the rank-against-weight table."""
    if not cfg.chattering_weight > 0:
        return ""
    found = crossing_weights(table, cfg.chattering_weight)
    return (f"<p>{_inline_markdown(crossing_sentence(found, cfg.chattering_weight))}</p>"
            + sortable_table(CROSSING_COLUMNS, found, classes="board"))


def _comparisons_section(cfg: LeaderboardConfig, rows: Sequence[dict], table: Sequence[dict]) -> list[str]:
    """The adjacent orders under both kinds of interval, Holm-corrected (:mod:`.multiplicity`): the
    sentence shown, the table folded (a full board only)."""
    found = [] if cfg.quick else board_comparisons(cfg, rows, table)
    if not found:
        return []
    return [f"<p>{_inline_markdown(comparisons_sentence(found))}</p>",
            _details("The adjacent orders under both kinds of interval", f"<p>{_inline_markdown(COMPARISONS_INTRO)}</p>"
                     + sortable_table(COMPARISON_COLUMNS, found, classes="board"))]


def _ablations_section(cfg: LeaderboardConfig, rows: Sequence[dict], table: Sequence[dict]) -> list[str]:
    """The ablations, apart from the ranking (:mod:`.ablations`): their table, shown."""
    entries = ablation_entries(rows, cfg, table)
    if not entries:
        return []
    return [f"<p>{_inline_markdown(ABLATIONS_INTRO)}</p>", sortable_table(ABLATION_COLUMNS, entries, classes="board")]


def page(out: Path, cfg: LeaderboardConfig, rows: Sequence[dict], table: Sequence[dict],
         runs: Mapping[str, Sequence[dict]], stamp: dict) -> tuple[str, list[str]]:
    """The page's HTML and the notes of what it left out (none: it needs no extra); ``out`` is where it
    goes (the page refers to no other file)."""
    sections = ["all", *cfg.scenarios]
    run_tables = runs_sections(runs)
    colours = agent_colours([e["agent"] for e in table if e["scenario"] == "all"] + list(cfg.agents))
    intro = introduction(cfg, stamp, list(rows))
    stamp_line, method, quick = intro[0], intro[1:5], intro[5:]
    parts = ["<h1>fsmc-gym leaderboard</h1>", f'<p class="note">{_inline_markdown(stamp_line)}</p>',
             *(f"<p><strong>{_inline_markdown(p)}</strong></p>" for p in quick),
             '<nav>' + "".join(f'<a href="#{_anchor(s)}">{html.escape(s)}</a>' for s in sections)
             + "".join(f'<a href="#{_runs_anchor(kind)}">{html.escape(kind.title.lower())}</a>'
                       for kind, _ in run_tables) + '<a href="#method">method</a></nav>']
    for scenario in sections:
        entries = [e for e in table if e["scenario"] == scenario]
        parts += [f'<section id="{_anchor(scenario)}">', f"<h2>{html.escape(table_title(cfg, scenario))}</h2>",
                  *_table_section(cfg, entries, scenario, colours), "</section>"]
        if scenario == "all":  # the verdict's reading, then the method, before the scenarios
            parts += ['<section id="method">', _details(
                "How to read it: the columns, the score, the intervals (the method)",
                "\n".join(f"<p>{_inline_markdown(p)}</p>" for p in method)
                + '<p class="note">Click a column header to sort by it (again to reverse); hover a point of a '
                  "plot for its values and intervals.</p>"),
                _details("The rank against the chattering weight", f"<p>{_inline_markdown(WEIGHT_TABLE_INTRO)}</p>"
                         + sortable_table(weight_columns(cfg), weight_entries(ranked_rows(rows, cfg), cfg),
                                                                         classes="board weights")
                         + _crossings_html(cfg, table)),
                *_sensitivity_section(table),
                *_sensing_section(cfg, table),
                *_fronts_section(cfg, table),
                *([] if cfg.quick else [f"<p>{_inline_markdown(participation_sentence(participation(table)))}</p>"]),
                *_comparisons_section(cfg, rows, table),
                *_ablations_section(cfg, rows, table), "</section>"]
    for kind, entries in run_tables:
        parts += [f'<section id="{_runs_anchor(kind)}">', f"<h2>{html.escape(kind.title)}</h2>",
                  f'<p class="note">{_inline_markdown(runs_note(kind, cfg.split))}</p>',
                  '<div class="wide">' + sortable_table(run_columns(kind), entries) + "</div>", "</section>"]
    parts.append(f"<footer>{html.escape(FOOTER)}</footer>")
    head = (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">\n'
            f"<title>fsmc-gym leaderboard ({html.escape(cfg.split)})</title>\n"
            f"<style>{STYLE}</style>\n</head>\n<body>\n")
    body = "\n".join(p for p in parts if p)
    stamp_json = html.escape(json.dumps(stamp), quote=False)
    return (head + body + f'\n<script type="application/json" id="board-stamp">{stamp_json}</script>\n'
            f"<script>{SORT_SCRIPT}</script>\n</body>\n</html>\n", [])


def write_page(out: Path, cfg: LeaderboardConfig, rows: Sequence[dict], table: Sequence[dict],
               runs: Mapping[str, Sequence[dict]] | None, stamp: dict) -> list[str]:
    """Write ``leaderboard.html`` into ``out`` (atomically); returns the notes of what it left out."""
    text, notes = page(Path(out), cfg, rows, table, runs or {}, stamp)
    atomic_write_bytes(Path(out) / PAGE_NAME, text.encode())
    return notes
