"""Tables as data (rotorstab.post.tables) and their Markdown, on synthetic results with known poles."""

from __future__ import annotations

import numpy as np
import pytest
from test_figures import synthetic_results

from rotorstab.post.tables import (
    critical_table,
    critical_table_markdown,
    markdown_table,
    mode_table,
    mode_table_markdown,
)


def test_mode_table_per_case_and_label():
    decay = np.array([0.5, 1.0, 3.0])
    table = mode_table(synthetic_results(decay))
    assert list(table["label"].values) == ["lag1_collective", "lag1_differential"]
    assert table["decay_rate"].dims == ("collective_pitch", "label") and table["decay_rate"].attrs["units"] == "1/s"
    np.testing.assert_allclose(table["decay_rate"].sel(label="lag1_differential"), decay + 0.1)
    np.testing.assert_allclose(table["frequency"].sel(label="lag1_collective"), 25.0)
    np.testing.assert_allclose(table["damping_ratio"].sel(label="lag1_collective"),
                               decay / np.abs(-decay + 2j * np.pi * 25.0))
    lines = mode_table_markdown(table, "bem")
    assert lines[0] == ("| collective pitch | bem lag1_collective decay rate (1/s) | bem lag1_collective damping "
                        "ratio (%) | bem lag1_differential decay rate (1/s) | bem lag1_differential damping "
                        "ratio (%) |")
    assert lines[2].startswith("| 0 | 0.500 | 0.318 | 0.600 |")


def test_critical_table_rows():
    rows = critical_table(synthetic_results(np.array([1.0, 1.5, 2.0])), 1.0)
    assert [r["system"] for r in rows] == ["complete", "collective", "differential", "structural"]
    assert rows[0]["label"] == "lag1_collective" and rows[0]["decay_rate"] == pytest.approx(1.5)
    assert rows[2]["decay_rate"] == pytest.approx(1.6)
    assert rows[3]["decay_rate"] == 0.0 and rows[3]["frequency"] == pytest.approx(25.5)
    lines = critical_table_markdown(rows)
    assert lines[-1] == "| structure without aerodynamics | lag1_collective | 25.50 | 0 | 0 |"


def test_markdown_table_empty_cells():
    assert markdown_table(["a", "b"], [["1", ""]]) == ["| a | b |", "|---|---|", "| 1 | |"]
