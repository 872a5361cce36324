"""The published report in pieces: one ``<case>.json`` beside each case's page, merged into the index.

A results store need not outlive the machine it was made on, so the report is published case by case: a
report over a store that holds some cases rewrites those cases' pages and pieces and keeps every other
case's, and the index is assembled from all the pieces in the folder. A case's piece has up to three parts,
each replaced only by a report that has something for it:

    page       its line in the case list, its run count and the finest run of each of its series
               (``finest``: records, ``sphbench.campaign.finest``; a piece published before records existed
               has markdown ``summary_rows`` instead, read back by ``finest.records_of_rows``), with its page
    sweeps     its rows of the sweeps' log (replaced with the page: they say how its runs were made)
    stability  its rows of the stability map, each with how it was made (a store with stability limits for the
               case replaces the rows of the configurations it has and keeps the others: ``merge_rows``)

The page and sweeps parts, and each stability row, say how they were made (``made``: date, versions,
machine, the report's note); the index lists each distinct ``made`` once, with the cases it covers.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

from sphbench.cases import CASES
from sphbench.campaign import finest
from sphbench.run.result import atomic_target

PARTS = ("page", "sweeps", "stability")
FORMAT = 1


def piece_path(out, case: str) -> Path:
    return Path(out) / f"{case}.json"


def write_piece(out, case: str, parts: dict) -> Path:
    """Lay ``parts`` (a subset of PARTS) over the case's published piece, atomically."""
    unknown = set(parts) - set(PARTS)
    if unknown:
        raise ValueError(f"parts: must be among {', '.join(PARTS)}, got {', '.join(sorted(unknown))}")
    path = piece_path(out, case)
    piece = read_piece(path)
    if piece is None and path.exists():
        raise FileExistsError(f"{path}: exists and is not a published piece of {case}; move it aside")
    piece = piece or {"format": FORMAT, "case": case}
    piece.update(parts)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_target(path) as tmp:
        Path(tmp).write_text(json.dumps(piece, indent=1, sort_keys=True) + "\n")
    return path


def _stability_key(entry: dict) -> tuple[str, str]:
    """A stability row's ({"row": markdown, "made": ...}) first two cells: its case and configuration."""
    return tuple(cell.strip() for cell in entry["row"].split("|")[1:3])


def merge_rows(old: list[dict], new: list[dict]) -> list[dict]:
    """Stability rows keyed by case and configuration: the new rows, after the old rows whose key they do not
    have."""
    fresh = {_stability_key(r) for r in new}
    return [r for r in old if _stability_key(r) not in fresh] + list(new)


def read_piece(path) -> dict | None:
    """A case's piece, or None where there is none (or it is not one: another JSON file, a newer format)."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        piece = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(piece, dict) or piece.get("format") != FORMAT or piece.get("case") != path.stem:
        return None
    return piece


def read_pieces(out) -> dict[str, dict]:
    """Every case's published piece in ``out``, by case name."""
    pieces = {}
    for name in sorted(CASES):
        piece = read_piece(piece_path(out, name))
        if piece is not None:
            pieces[name] = piece
    return pieces


def _made_line(made: dict, cases: list[str]) -> str:
    versions = ", ".join(f"{k} {v}" for k, v in made["versions"].items())
    line = f"- {', '.join(cases)}: generated {made['generated']} ({versions}; machine: {made['machine']})."
    return line + (f" {made['note']}" if made.get("note") else "")


def page_records(case: str, piece: dict) -> list[dict]:
    """The finest-run records of a case's page part (read back from markdown rows in an older piece)."""
    page = piece.get("page")
    if not page:
        return []
    if "finest" in page:
        return page["finest"]
    return finest.records_of_rows(case, page.get("summary_rows", []), page["made"]["machine"])


def _studies(out, cases) -> list[str]:
    """The section linking the published pages that are no case's (a study: ensembles, sound speeds, a
    parameter sweep), each by its title, its first line."""
    pages = sorted(p for p in Path(out).glob("*.md") if p.stem not in cases and p.name != "index.md")
    if not pages:
        return []
    titles = [(p.name, p.read_text(encoding="utf-8").partition("\n")[0].lstrip("# ").strip()) for p in pages]
    return ["## Studies", "", *[f"- [{title or name}]({name})" for name, title in titles], ""]


def assemble_index(out, stability_header: Callable[[], list[str]]) -> Path:
    """``out/index.md`` from every piece in ``out``: the case x scheme matrix of verdicts, the ladders' and the
    drift runs' tables, the case list, how each piece was made, the sweeps and the stability map
    (``stability_header()``: its heading and table head, asked for only when there are rows: it computes the
    linear prediction)."""
    pieces = read_pieces(out)
    runs = sum(p["page"]["runs"] for p in pieces.values() if "page" in p)
    with_page = [n for n, p in pieces.items() if "page" in p]
    records = [r for n in with_page for r in page_records(n, pieces[n])]
    lines = ["# sphbench results", "",
             f"Assembled {time.strftime('%Y-%m-%d %H:%M')} from the published pages of {len(with_page)} cases "
             f"({runs} runs); each was made from a results store, as listed under \"How the pages were made\". "
             "A page is rendered again from its own tables when the report's layout or a metric's declaration "
             "changes and its runs are not repeated: a metric whose bar was withdrawn since reads reported, one "
             "declared chaotic since reads indeterminate for its single runs, and its orders are judged again "
             "by the current rule; an error whose definition changed needs the runs again.",
             "", *finest.matrix(records), *finest.tables(records),
             "## Cases", "", *[pieces[n]["page"]["case_line"] for n in with_page], "",
             *_studies(out, with_page),
             "## How the pages were made", ""]
    made_of: dict[str, tuple[dict, list[str]]] = {}
    for name, piece in pieces.items():
        page_made = piece.get("page", {}).get("made")
        made_parts = [(part, piece[part]["made"]) for part in ("page", "sweeps") if part in piece]
        made_parts += [("stability", r["made"]) for r in piece.get("stability", {}).get("rows", [])]
        for part, made in made_parts:
            entry = made_of.setdefault(json.dumps(made, sort_keys=True), (made, []))
            # a part made apart from its page (a stability study from another store) is named
            label = name if part == "page" or made == page_made else f"{name} ({part})"
            if label not in entry[1]:
                entry[1].append(label)
    for made, cases in sorted(made_of.values(), key=lambda e: e[0]["generated"]):
        lines.append(_made_line(made, cases))
    lines.append("")
    sweeps = sorted((row for p in pieces.values() for row in p.get("sweeps", {}).get("rows", [])),
                    key=lambda r: r.split("|")[2])   # by start time
    if sweeps:
        lines += ["## Sweeps", "", "Each sweep's wall time on the machine its row names.", "",
                  "| case | started | runs | ran | skipped | wall time (min) | workers | machine |",
                  "|---|---|---|---|---|---|---|---|", *sweeps, ""]
    # by case and configuration, whichever store each row came from
    entries = [r for p in pieces.values() for r in p.get("stability", {}).get("rows", [])]
    stability = [r["row"] for r in sorted(entries, key=_stability_key)]
    if stability:
        lines += [*stability_header(), *stability, ""]
    path = Path(out) / "index.md"
    with atomic_target(path) as tmp:
        Path(tmp).write_text("\n".join(lines) + "\n")
    return path
