"""Verdict rows and the REPORT.md section of the equal-budget peers, from result files."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from dualarm_cli.report.peer_report import section_peers
from dualarm_cli.report.peer_verdicts import anytime_median, peer_rows


def _write(root, improved: float, es: float, readings=None):
    folder = root / "optimize" / "table1"
    folder.mkdir(parents=True)
    rows = [
        ("improved", "ga", improved, 1000.0),
        ("gradient (reference)", "reference", 16.8, 700.0),
        ("es_log (peer)", "peer", es, 1000.0),
        ("random_search (peer)", "peer", 500.0, 1000.0),
    ]
    pd.DataFrame(
        [
            {
                "run": r,
                "kind": k,
                "trials": 3,
                "median": m,
                "min": m,
                "max": m,
                "ci_low": m,
                "ci_high": m,
                "evaluations": e,
                "budget": 1000,
            }
            for r, k, m, e in rows
        ]
    ).to_csv(folder / "peers.csv", index=False)
    summary = {
        "peers": {
            "budget": 1000,
            "budget_source": "matched to improved",
            "rows": {
                r: {
                    "kind": k,
                    "trials": 3,
                    "median": m,
                    "min": m,
                    "max": m,
                    "ci": [m, m],
                    "evaluations": e,
                }
                for r, k, m, e in rows
            },
        }
    }
    (folder / "summary.json").write_text(json.dumps(summary))
    # the ES's best so far: 300 after 100 evaluations, 60 after 500, es at 1000
    hist = [
        {"run": "es_log (peer)", "test": t, "evaluations": n, "best_fitness": v}
        for t in (1, 2, 3)
        for n, v in ((100, 300.0), (500, 60.0), (1000, es))
    ]
    pd.DataFrame(hist).to_csv(folder / "history_references.csv", index=False)
    if readings is not None:
        (root / "readings").mkdir()
        pd.DataFrame(
            [
                {
                    "reading": name,
                    "algorithm": "improved",
                    "scheme": 1,
                    "median_best_fitness": m,
                    "median_evaluations": n,
                }
                for name, m, n in readings
            ]
        ).to_csv(root / "readings" / "readings.csv", index=False)


@pytest.mark.parametrize(("improved", "es", "holds"), [(220.0, 37.0, "no"), (20.0, 37.0, "yes")])
def test_table_row_compares_the_matched_run_with_the_best_peer(tmp_path, improved, es, holds):
    _write(tmp_path, improved, es)
    (row,) = peer_rows(tmp_path)
    assert row.holds == holds
    assert f"improved {improved:g} vs best peer es_log {es:g}" in row.ours
    assert "1000 evaluations" in row.ours


def test_reading_rows_read_the_peers_at_the_readings_budget(tmp_path):
    _write(tmp_path, 220.0, 37.0, [("early", 100.0, 500), ("late", 50.0, 4000)])
    _, early, late = peer_rows(tmp_path)
    assert "vs best peer es_log 60 at 500 evaluations" in early.ours
    assert early.holds == "no"
    assert "at 1000 evaluations; the reading spent more" in late.ours
    assert late.holds == "no"


def test_anytime_median_is_the_best_so_far_at_the_count():
    h = pd.DataFrame(
        {"test": [1, 1, 2, 2], "evaluations": [10, 20, 10, 30], "best_fitness": [5, 3, 6, 2]}
    )
    assert anytime_median(h, 20) == pytest.approx(4.5)  # 3 and 6
    assert anytime_median(h, 30) == pytest.approx(2.5)
    assert anytime_median(h, 5) != anytime_median(h, 5)  # nothing yet: NaN


def test_report_section_names_budget_and_rows(tmp_path):
    _write(tmp_path, 220.0, 37.0)
    text = section_peers(tmp_path)
    assert "1000 evaluations (matched to improved)" in text
    assert "| es_log (peer)" in text and "| improved" in text


def _front_summary(tmp_path, dominated: bool, share: float | None = None):
    import json

    folder = tmp_path / "optimize" / "table1"
    folder.mkdir(parents=True)
    where = {
        "paper_best": 107.7,
        "front_min_fitness": 16.8,
        "ratio": 107.7 / 16.8,
        "dominated_t_f_range_s": [3.3, 10.4],
        "every_reachable_pair_dominated": dominated,
        "dominated_share": 1.0 if dominated else share,
        "dominated_but_gaps": dominated or share >= 0.999,
    }
    summary = {"front": {"weights": 25, "paper_best_against_front": {"table1": where}}}
    (folder / "summary.json").write_text(json.dumps(summary))
    return tmp_path


def test_the_front_row_says_whether_the_papers_best_is_dominated(tmp_path):
    from dualarm_cli.report.peer_verdicts import front_rows

    (row,) = front_rows(_front_summary(tmp_path, dominated=True))
    assert row.holds == "no" and "6.41×" in row.ours and "3.30–10.40 s" in row.ours
    assert row.paper == "107.7"


def test_the_front_row_holds_when_some_pair_is_not_dominated(tmp_path):
    from dualarm_cli.report.peer_verdicts import front_rows

    (row,) = front_rows(_front_summary(tmp_path, dominated=False, share=0.9))
    assert row.holds == "yes" and "90 % of the pairs dominated" in row.ours


def test_a_sliver_between_the_fronts_weights_does_not_put_the_best_on_it(tmp_path):
    from dualarm_cli.report.peer_verdicts import front_rows

    (row,) = front_rows(_front_summary(tmp_path, dominated=False, share=0.9996))
    assert row.holds == "no" and "slivers under 0.1 %" in row.ours


def test_no_front_no_row(tmp_path):
    from dualarm_cli.report.peer_verdicts import front_rows

    assert front_rows(tmp_path) == []
