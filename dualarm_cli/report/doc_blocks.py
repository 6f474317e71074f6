"""Generated blocks in the docs: the result tables a page shows, copied from ``results/``.

A page of ``docs/`` (or the README) shows a result table only inside a block::

    <!-- results: optimize/table1/table1.md -->
    ...the file's text, written by the run...
    <!-- /results -->

whose body is the named file of the results folder, byte for byte. ``dualarm reproduce``
into the project's own ``results/`` rewrites every block (:func:`sync_doc_blocks`); a test
fails when a committed block differs from the committed results (:func:`stale_blocks`), so
no figure on a page outlives the run that computed it. Prose gives no result numbers.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

from dualarm_cli.errors import DualarmError
from dualarm_cli.runtime.files import atomic_write_text

BLOCK = re.compile(
    r"(?P<begin><!-- results: (?P<path>[^ >]+) -->\n)(?P<body>.*?)(?P<end><!-- /results -->)",
    re.S,
)


class Block(NamedTuple):
    """One generated block: the page, the results file it shows, and whether it differs."""

    page: Path
    source: str
    stale: bool


def pages(project: Path) -> list[Path]:
    """The pages that may hold blocks: ``README.md`` and ``docs/*.md``."""
    return [project / "README.md", *sorted((project / "docs").glob("*.md"))]


def _source_text(results: Path, rel: str, page: Path) -> str:
    path = (results / rel).resolve()
    if results.resolve() not in path.parents or not path.is_file():
        raise DualarmError(f"{page}: block names {rel!r}, which is not a file of {results}")
    text = path.read_text(encoding="utf-8")
    return text if text.endswith("\n") else text + "\n"


def _render(text: str, results: Path, page: Path) -> tuple[str, list[Block]]:
    found: list[Block] = []

    def fill(m: re.Match) -> str:
        body = _source_text(results, m["path"], page)
        found.append(Block(page, m["path"], body != m["body"]))
        return m["begin"] + body + m["end"]

    return BLOCK.sub(fill, text), found


def doc_blocks(project: Path, results: Path) -> list[Block]:
    """Every block of the project's pages, each marked stale when it differs from results.

    Raises:
        DualarmError: A block names a file that is not in ``results``.
    """
    blocks: list[Block] = []
    for page in pages(project):
        if page.is_file():
            blocks += _render(page.read_text(encoding="utf-8"), results, page)[1]
    return blocks


def stale_blocks(project: Path, results: Path) -> list[Block]:
    """The blocks whose body is not the results file they name."""
    return [b for b in doc_blocks(project, results) if b.stale]


def sync_doc_blocks(project: Path, results: Path) -> list[Path]:
    """Rewrites every stale block from ``results``; returns the pages rewritten."""
    written = []
    for page in pages(project):
        if not page.is_file():
            continue
        text = page.read_text(encoding="utf-8")
        new, found = _render(text, results, page)
        if any(b.stale for b in found):
            atomic_write_text(page, new)
            written.append(page)
    return written
