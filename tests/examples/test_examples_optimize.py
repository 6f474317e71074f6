"""Examples (a) and (b) of examples/: they run, and (b) lands in Table 1, Figure 5, REPORT.md."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
from output_support import check_output
from typer.testing import CliRunner

from dualarm_cli.cli import app

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()


PACKAGED = ROOT / "dualarm_cli" / "examples"


def test_example_a_is_at_most_ten_lines_and_prints_the_fitness(tmp_path):
    """The shipped module, run with ``python -m`` from an empty folder, and the checkout's
    thin script, print the same value."""
    code = [
        line
        for line in (PACKAGED / "fitness_of_my_intervals.py").read_text().splitlines()
        if line.strip() and not line.lstrip().startswith(("#", '"""'))
    ]
    assert len(code) <= 12  # the 5 lines of docs/api.md (a) in main() and its __main__ call
    values = []
    for args in (
        ["-m", "dualarm_cli.examples.fitness_of_my_intervals"],
        [str(ROOT / "examples" / "fitness_of_my_intervals.py")],
    ):
        out = subprocess.run(
            [sys.executable, *args],
            capture_output=True,
            text=True,
            check=True,
            timeout=120,
            cwd=tmp_path,
            env={**os.environ, "PYTHONPATH": str(ROOT)},
        )
        values.append(float(out.stdout.split()[0]))
    assert values[0] == values[1]
    assert 100 < values[0] < 5000  # a uniform 10 s timing: t_f² = 100 plus jerk and penalties


def test_example_b_uses_only_the_public_api():
    text = (PACKAGED / "de_plugin.py").read_text()
    imports = [line for line in text.splitlines() if "dualarm_cli" in line and "import" in line]
    assert imports == ["from dualarm_cli import SearchResult"]


def test_example_b_lands_in_table_1_figure_5_and_the_report(tmp_path, monkeypatch, draft_figures):
    """DE's row, its history (Figure 5's curve) and Figure 5 saved, drafted: built from that
    history, not drawn (test_table1_outputs draws Figure 5); REPORT.md names DE."""
    monkeypatch.chdir(ROOT)  # the YAML's relative paths name the checkout's configs/
    res = runner.invoke(
        app,
        [
            "optimize",
            "--config",
            "examples/table1_with_de.yaml",
            "--set",
            "experiment.trials=1",
            "--set",
            "optimizer.generations=3",
            "--set",
            "optimizer.population_size=8",
            "--set",
            "optimizer.evaluation_budget=1500",
            "--set",
            "references.cma=false",
            "--set",
            "references.gradient=false",
            "--set",
            "references.toppra=false",
            "--set",
            "experiment.extra_runs=[{label: DE (scipy), algorithm: 'examples.de_plugin:solve', "
            "settings: {popsize: 2}}]",
            "--no-cache",
            "--quiet",
            "--out",
            str(tmp_path / "optimize" / "table1"),
        ],
        env={**os.environ, "DUALARM_CACHE": "off"},
    )
    assert res.exit_code == 0, res.output
    run = tmp_path / "optimize" / "table1"
    table = pd.read_csv(run / "table1.csv")
    assert "DE (scipy)" in set(table["run"])
    de = table[table["run"] == "DE (scipy)"]
    assert de["paper_best_fitness"].isna().all() and de["best_fitness"].notna().all()
    history = pd.read_csv(run / "history.csv")
    assert (history["run"] == "DE (scipy)").sum() >= 2  # its per-generation curve
    check_output(run / "figure_5.png", drafted=True)
    res = runner.invoke(app, ["report", "--results", str(tmp_path), "--quiet"])
    assert res.exit_code == 0, res.output
    assert "DE (scipy)" in (tmp_path / "REPORT.md").read_text()
