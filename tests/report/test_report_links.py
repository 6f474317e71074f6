"""REPORT.md's links to docs/ open where the report is read: relative in the checkout,
the installed package's own copy of the docs otherwise."""

from __future__ import annotations

from pathlib import Path

from dualarm_cli.config import resources
from dualarm_cli.report import paper_report

ROOT = Path(__file__).resolve().parents[2]


def test_in_the_checkout_the_links_are_relative_and_resolve(tmp_path):
    prefix = paper_report._docs_prefix(tmp_path)
    assert not Path(prefix).is_absolute()
    assert (tmp_path / prefix / "docs" / "transport.md").resolve() == ROOT / "docs/transport.md"


def test_an_installed_package_links_its_own_copy_of_the_docs(tmp_path, monkeypatch):
    """A wheel's ``dualarm_cli/_data/docs`` (setup.py copies docs/ there)."""
    package = tmp_path / "site-packages" / "dualarm_cli"
    (package / "_data" / "docs").mkdir(parents=True)
    (package / "_data" / "docs" / "api.md").write_text("# api\n")
    monkeypatch.setattr(resources, "PACKAGE_DIR", package)
    prefix = paper_report._docs_prefix(tmp_path / "elsewhere")
    assert prefix == f"{package / '_data'}/"
    assert Path(prefix, "docs", "api.md").is_file()
