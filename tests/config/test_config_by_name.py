"""``--config NAME`` names a packaged experiment in any folder; a path is a path."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config.resources import experiments_dir, packaged_experiments, resolve_experiment
from dualarm_cli.errors import ConfigError

runner = CliRunner()


def test_a_bare_name_is_the_packaged_experiment_in_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert {"table1", "table2", "transport", "control"} <= set(packaged_experiments())
    assert resolve_experiment("table2") == experiments_dir() / "table2.yaml"
    (tmp_path / "table2").write_text("{}\n")  # a file of that name here is the user's
    assert resolve_experiment("table2") == tmp_path.joinpath("table2").relative_to(tmp_path)
    assert str(resolve_experiment("mine.yaml")) == "mine.yaml"  # a path: the loader's error


def test_an_unknown_bare_name_lists_the_packaged_experiments():
    with pytest.raises(ConfigError, match=r"nosuch: no such file.*table1, table2, transport"):
        resolve_experiment("nosuch")


def test_the_cli_takes_a_name_and_refuses_an_unknown_one_in_one_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = runner.invoke(app, ["plan", "--config", "nosuch", "--out", "o", "--quiet"])
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and "packaged experiment" in lines[0]
    assert not (tmp_path / "o").exists()
    res = runner.invoke(app, ["plan", "--config", "plan", "--out", "o", "--quiet"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "o" / "config.yaml").is_file()
