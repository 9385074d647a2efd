"""README tables are generated from their CSVs, and a stale one is caught."""

from pathlib import Path

import pytest

from seqreward.experiments.results_tables import markdown_table, render_tables, stale_tables

ROOT = Path(__file__).resolve().parent.parent


def test_every_readme_table_matches_its_csv():
    text = (ROOT / "README.md").read_text()
    assert stale_tables(text, ROOT) == [], "run: .venv/bin/python scripts/render-results.py"


def test_a_table_is_rendered_from_its_csv_and_a_stale_one_is_found(tmp_path):
    (tmp_path / "r.csv").write_text("method,success,note\nsdtw+,1.00,a|b\not,0.50,\n")
    text = "intro\n<!-- results-table: r.csv -->\n| old |\n<!-- /results-table -->\nend\n"
    assert stale_tables(text, tmp_path) == ["r.csv"]
    rendered = render_tables(text, tmp_path)
    assert rendered == (
        "intro\n<!-- results-table: r.csv -->\n"
        "| method | success | note |\n|---|---|---|\n"
        "| sdtw+ | 1.00 | a\\|b |\n| ot | 0.50 |  |\n"
        "<!-- /results-table -->\nend\n"
    )
    assert stale_tables(rendered, tmp_path) == []
    (tmp_path / "r.csv").write_text("method,success,note\nsdtw+,0.90,\not,0.50,\n")
    assert stale_tables(rendered, tmp_path) == ["r.csv"]


def test_columns_select_and_order_and_unknown_ones_are_named(tmp_path):
    (tmp_path / "r.csv").write_text("a,b,c\n1,2,3\n")
    assert markdown_table(tmp_path / "r.csv", ["c", "a"]) == "| c | a |\n|---|---|\n| 3 | 1 |\n"
    with pytest.raises(ValueError, match=r"no column\(s\) \['z'\]"):
        markdown_table(tmp_path / "r.csv", ["z"])
    with pytest.raises(FileNotFoundError, match="regenerate"):
        markdown_table(tmp_path / "missing.csv")
