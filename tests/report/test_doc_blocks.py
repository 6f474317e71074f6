"""Generated blocks of the docs (report/doc_blocks.py): a page's result table is the file
the run wrote, and a committed page that drifted from the committed results fails here."""

from __future__ import annotations

from pathlib import Path

import pytest

from dualarm_cli.errors import DualarmError
from dualarm_cli.report.doc_blocks import doc_blocks, stale_blocks, sync_doc_blocks

ROOT = Path(__file__).resolve().parents[2]


def test_the_committed_pages_show_the_committed_results():
    stale = stale_blocks(ROOT, ROOT / "results")
    assert not stale, [f"{b.page.relative_to(ROOT)} ← results/{b.source}" for b in stale]


def _project(tmp_path: Path, body: str) -> Path:
    (tmp_path / "docs").mkdir()
    (tmp_path / "results" / "t").mkdir(parents=True)
    (tmp_path / "results" / "t" / "table.md").write_text("| a |\n|---|\n| 1.25 |\n")
    (tmp_path / "README.md").write_text("# x\n")
    page = "intro\n<!-- results: t/table.md -->\n" + body + "<!-- /results -->\nafter\n"
    (tmp_path / "docs" / "page.md").write_text(page)
    return tmp_path


def test_a_block_that_differs_from_its_file_is_stale_and_sync_rewrites_only_the_body(tmp_path):
    project = _project(tmp_path, "| a |\n|---|\n| 1.24 |\n")  # a number typed by hand
    (block,) = stale_blocks(project, project / "results")
    assert block.source == "t/table.md" and block.page.name == "page.md"
    assert sync_doc_blocks(project, project / "results") == [project / "docs" / "page.md"]
    text = (project / "docs" / "page.md").read_text()
    assert text == "intro\n<!-- results: t/table.md -->\n| a |\n|---|\n| 1.25 |\n" + (
        "<!-- /results -->\nafter\n"
    )
    assert stale_blocks(project, project / "results") == []
    assert sync_doc_blocks(project, project / "results") == []  # nothing left to write


def test_an_empty_block_is_stale_until_synced(tmp_path):
    project = _project(tmp_path, "")
    assert [b.stale for b in doc_blocks(project, project / "results")] == [True]


@pytest.mark.parametrize("name", ["t/missing.md", "../README.md", "t"])
def test_a_block_naming_no_file_of_the_results_is_an_error_naming_the_page(tmp_path, name):
    project = _project(tmp_path, "")
    page = project / "docs" / "page.md"
    page.write_text(page.read_text().replace("t/table.md", name))
    with pytest.raises(DualarmError, match=r"page\.md: block names"):
        stale_blocks(project, project / "results")


def _anchors(page: Path) -> set[str]:
    """GitHub's anchors of a page's headings: lower case, punctuation dropped, spaces '-'."""
    import re

    heads = [ln.lstrip("#").strip() for ln in page.read_text().splitlines() if ln.startswith("#")]
    return {re.sub(r"[^\w\- ]", "", h.lower()).replace(" ", "-") for h in heads}


def test_every_verdict_row_links_to_a_section_that_exists():
    import pandas as pd

    links = pd.read_csv(ROOT / "results" / "verdicts.csv")["docs"].dropna()
    assert len(links) and all("#" in link for link in links), list(links)
    for link in set(links):
        page, _, anchor = link.partition("#")
        assert anchor in _anchors(ROOT / page), f"{link}: no such heading in {page}"
