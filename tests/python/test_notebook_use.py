"""What a researcher in a notebook expects (issue 30): train() comes back in a minute by default
(the CLI's ten minutes are for a run started on purpose), results show as HTML tables, equal models
compare equal, and a complete result has no interruption."""
import inspect
import subprocess

import pytest

import saunter
import saunter._saunter as ext
from conftest import SOURCE_DIR


# ---- train's budget --------------------------------------------------------------------------------

def test_train_defaults_to_a_one_minute_budget_in_python_only(saunter_exe):
    assert inspect.signature(saunter.train).parameters["budget"].default == "1m"
    row = next(r for r in ext._spec["train"][1] if r["name"] == "budget")
    assert row["default"] == "1m" and row["default_cli"] == "10m"
    assert "Python's default is '1m', the CLI's '10m'" in row["help_python"]
    assert "budget='1m'" in saunter.train.__doc__
    # The CLI keeps its ten minutes, and its help does not speak of Python's default.
    text = subprocess.run([saunter_exe, "train", "--help"], capture_output=True, text=True, check=True).stdout
    assert "Python's default" not in text
    assert row["help_cli"] in text


# ---- results in a notebook --------------------------------------------------------------------------

def test_a_result_shows_as_its_repr_and_its_tables_in_html():
    b = saunter.basin(init="a", cells=12, steps=20)
    page = b._repr_html_()
    assert page.startswith("<div><pre>") and page.count("<table>") >= 1
    assert saunter._html.escape(repr(b)) in page
    # A long table: its first and last rows, and how many it has.
    cells = b.cells
    n = len(next(iter(cells.values())))
    assert n == 144 and f"<code>cells</code>: {n} rows x {len(cells)} columns" in page
    body = page.split("<code>cells</code>")[1].split("</table>")[0]
    assert body.count("<tr>") == 1 + 10 + 1  # the header, 5 + 5 rows and the "..." row


def test_table_cells_are_escaped():
    page = saunter._table_html("t<1>", {"a<b": ["<script>", "x&y"], "n": [0.1, float("nan")]})
    assert "<script>" not in page and "&lt;script&gt;" in page and "x&amp;y" in page
    assert "<th>a&lt;b</th>" in page and "<code>t&lt;1&gt;</code>" in page
    assert "<td>0.1</td>" in page and "<td></td>" in page  # NaN: an empty cell, as in the CSVs


def test_interruption_is_none_on_a_complete_result_and_says_how_to_resume_on_a_stopped_one():
    assert saunter.fixed_point(slope=0.078).interruption is None

    def stop(done, total, unit):
        if done > 0:
            raise KeyboardInterrupt()

    with pytest.raises(KeyboardInterrupt) as e:
        saunter.basin(init="a", cells=300, steps=50, threads=1, progress=stop)
    r = e.value.result
    assert not r.complete and isinstance(r.interruption, str) and r.interruption


# ---- model equality --------------------------------------------------------------------------------

def test_models_are_equal_when_they_are_the_same_model_with_the_same_values(tmp_path):
    a = saunter.Model("arc-foot")
    shipped = saunter.Model("arc-foot", params=SOURCE_DIR / "data" / "models" / "arc_foot.toml")
    assert a == saunter.Model("arc-foot") and a == shipped and hash(a) == hash(shipped)
    assert a != saunter.Model("compass-gait") and a != saunter.Model("rimless")
    heavy = tmp_path / "heavy.toml"
    heavy.write_text('model = "arc-foot"\n[parameters]\nm2 = 2.5\n')
    assert a != saunter.Model("arc-foot", params=heavy)
    assert a != "arc-foot" and (a == "arc-foot") is False  # not equal to its name
    assert len({a, saunter.Model("arc-foot"), shipped, saunter.Model("rimless")}) == 2
