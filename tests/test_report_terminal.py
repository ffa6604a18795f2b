"""`fuzzynav report` fits its tables to the terminal: at 80 or 120 columns no cell is cut.

The database is the random one of ``conftest.results_db``. What must be printed is
taken from :func:`~fuzzynav.bench.report.table_rows` / ``paired_rows`` (the cells the
Markdown report holds too); the printed text is parsed back into cells.
"""

from __future__ import annotations

import itertools
import os
import pty
import re
import struct
import subprocess
import sys

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzynav.bench.report import (
    MAIN_COLUMNS,
    PAIRED_COLUMNS,
    _column_groups,
    family_reports,
    load_results,
    paired_rows,
    table_rows,
)
from fuzzynav.cli import main

ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")


def _cells(text: str, sep: str) -> list[list[str]]:
    return [
        [c.strip() for c in line.strip().strip(sep).split(sep)]
        for line in text.splitlines()
        if line.strip().startswith(sep)
    ]


def _check_fits(printed: str, width: int, db) -> None:
    assert "…" not in printed
    too_wide = [line for line in printed.splitlines() if len(line) > width]
    assert not too_wide, too_wide[:2]
    body = _cells(printed, "│")
    heads = {h for row in _cells(printed, "┃") for h in row}
    reports = family_reports(load_results(db))
    assert reports
    for report in reports:
        tables = [(table_rows(report), MAIN_COLUMNS), (paired_rows(report), PAIRED_COLUMNS)]
        for rows, columns in tables:
            assert {h for h, _ in columns} <= heads
            for row in rows:
                # every cell is printed whole, on a line that starts with its planner
                for cell in row[1:]:
                    assert any(line[0] == row[0] and cell in line[1:] for line in body), (
                        row[0],
                        cell,
                    )


@pytest.mark.parametrize("width", [80, 120])
def test_tables_fit_columns(results_db, width, monkeypatch, capsys):
    monkeypatch.setenv("COLUMNS", str(width))
    assert main(["report", str(results_db)]) == 0
    _check_fits(capsys.readouterr().out, width, results_db)


def test_piped_output_keeps_one_table_per_family(results_db, monkeypatch, capsys):
    monkeypatch.delenv("COLUMNS", raising=False)
    assert main(["report", str(results_db)]) == 0
    printed = capsys.readouterr().out
    assert "(1/" not in printed  # not split
    _check_fits(printed, 240, results_db)


def test_tables_fit_a_real_80_column_terminal(results_db):
    """No $COLUMNS: the width comes from the terminal (a pty of 80 x 24)."""
    import fcntl
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
    env = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "LINES")}
    proc = subprocess.Popen(
        [sys.executable, "-m", "fuzzynav.cli", "report", str(results_db)],
        stdin=subprocess.DEVNULL,
        stdout=slave,
        stderr=subprocess.PIPE,
        env=env,
    )
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 65536)
        except OSError:  # EIO: the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err.decode()
    printed = ANSI.sub("", b"".join(chunks).decode()).replace("\r", "")
    _check_fits(printed, 80, results_db)


@given(
    widths=st.lists(st.integers(1, 60), min_size=1, max_size=15),
    width=st.integers(10, 300),
)
def test_column_groups_cover_every_column_once_and_fit(widths, width):
    groups = _column_groups(widths, width)
    assert all(g[0] == 0 for g in groups)
    rest = [i for g in groups for i in g[1:]]
    assert rest == list(range(1, len(widths)))  # each column once, in order
    for g in groups:
        used = 1 + sum(widths[i] + 3 for i in g)
        assert used <= width or len(g) <= 2  # only a column too wide alone overflows
    # greedy: the next group's first column would not have fitted in the previous group
    for a, b in itertools.pairwise(groups):
        assert 1 + sum(widths[i] + 3 for i in [*a, b[1]]) > width


def test_names_in_the_report_print_literally(results_db, tmp_path):
    """A family or planner name that looks like rich markup is printed as it is."""
    import shutil
    import sqlite3

    db = tmp_path / "markup.sqlite"
    shutil.copy(results_db, db)
    with sqlite3.connect(db) as conn:
        family = conn.execute("SELECT family FROM runs LIMIT 1").fetchone()[0]
        conn.execute("UPDATE runs SET family = ? WHERE family = ?", ("[red]fam[/red]", family))
    proc = subprocess.run(
        [sys.executable, "-c", "from fuzzynav.cli import main; main()", "report", str(db)],
        capture_output=True,
        text=True,
        env={**os.environ, "COLUMNS": "200"},
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "[red]fam[/red]" in proc.stdout
