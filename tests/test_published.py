"""The published report's pieces (sphbench.campaign.published): one per case, merged into the index."""

import json

import pytest

from sphbench.campaign.published import assemble_index, merge_rows, read_pieces, write_piece

MADE_A = {"generated": "2026-01-01 10:00", "versions": {"sphbench": "1"}, "machine": "m1", "note": "piece A."}
MADE_B = {"generated": "2026-02-01 10:00", "versions": {"sphbench": "2"}, "machine": "m2", "note": ""}


def _page(made, case, runs=2):
    record = {"case": case, "series": "diffusion=delta", "scheme": "delta", "configuration": "", "drift": False,
              "dx": 0.1, "particles": 10, "steps": 5, "loop_time_s": 1.0, "machine": made["machine"], "runs": runs,
              "passed": ["a"], "failed": [], "verdicts": {"pass": 1}, "orders": "one run"}
    return {"made": made, "runs": runs, "case_line": f"- [{case}]({case}.md): line", "finest": [record]}


def test_a_later_piece_replaces_only_the_parts_it_has(tmp_path):
    rows = [{"row": "| jet | a=1 | 1 |", "made": MADE_A}]
    write_piece(tmp_path, "jet", {"page": _page(MADE_A, "jet"), "stability": {"rows": rows}})
    write_piece(tmp_path, "jet", {"page": _page(MADE_B, "jet", runs=5)})
    piece = read_pieces(tmp_path)["jet"]
    assert piece["page"]["runs"] == 5 and piece["stability"]["rows"] == rows
    text = assemble_index(tmp_path, lambda: ["## Stability map", ""]).read_text()
    # each distinct way of making names its cases once; a part made apart from its page says which part
    assert "- jet (stability): generated 2026-01-01 10:00 (sphbench 1; machine: m1). piece A." in text
    assert "- jet: generated 2026-02-01 10:00 (sphbench 2; machine: m2)." in text
    assert "| jet | a=1 | 1 |" in text and "(5 runs)" in text
    # a later bisection replaces the rows of its configurations only
    later = [{"row": "| jet | a=1 | 2 |", "made": MADE_B}, {"row": "| jet | a=2 | 3 |", "made": MADE_B}]
    assert merge_rows(rows + [{"row": "| jet | a=3 | 4 |", "made": MADE_A}], later) == \
        [{"row": "| jet | a=3 | 4 |", "made": MADE_A}, *later]


def test_cases_made_alike_share_a_line_and_the_tables_hold_every_case(tmp_path):
    for case in ("soliton", "bubble"):
        write_piece(tmp_path, case, {"page": _page(MADE_A, case), "sweeps": {"made": MADE_A, "rows": [
            f"| {case} | 2026-01-0{1 if case == 'soliton' else 2}T00:00 | 1 | 1 | 0 | 1.0 | 1 | m1 (2 cores) |"]}})
    text = assemble_index(tmp_path, list).read_text()
    assert text.count("generated 2026-01-01 10:00") == 1 and "- bubble, soliton: generated" in text
    sweeps = [line for line in text.splitlines() if line.startswith("| soliton | 2026") or
              line.startswith("| bubble | 2026")]
    assert [s.split("|")[1].strip() for s in sweeps] == ["soliton", "bubble"]   # by start time
    assert "| [bubble](bubble.md) | diffusion=delta | `delta` | 0.1 | 10 | 5 | 1 | M1 | a | - | 0 | one run |" in text
    assert "- [soliton](soliton.md): line" in text and "| [soliton](soliton.md) | [1 / 0 (0)](soliton.md#" in text


def test_files_that_are_not_pieces_are_left_alone(tmp_path):
    (tmp_path / "jet.json").write_text(json.dumps({"format": 1, "case": "beach"}))   # names another case
    (tmp_path / "beach.json").write_text("not json")
    (tmp_path / "notes.json").write_text("{}")
    assert read_pieces(tmp_path) == {}
    with pytest.raises(FileExistsError, match="jet.json: exists and is not a published piece of jet"):
        write_piece(tmp_path, "jet", {"page": _page(MADE_A, "jet")})   # never written over
    with pytest.raises(ValueError, match="parts: must be among page, sweeps, stability"):
        write_piece(tmp_path, "jet", {"pages": {}})


def test_the_index_links_the_studies_beside_the_case_pages(tmp_path):
    """A published page that is no case's (a study) is linked from the index by its title; case pages and the
    index itself are not studies."""
    write_piece(tmp_path, "jet", {"page": _page(MADE_A, "jet")})
    (tmp_path / "jet.md").write_text("# jet\n")
    (tmp_path / "ensembles.md").write_text("# Which metrics are chaotic\n\ntext\n")
    text = assemble_index(tmp_path, list).read_text()
    studies = text.split("## Studies\n\n")[1].split("\n\n")[0]
    assert studies == "- [Which metrics are chaotic](ensembles.md)"
    assemble_index(tmp_path, list)   # again, with index.md there: still one study
    assert (tmp_path / "index.md").read_text().count("](ensembles.md)") == 1
