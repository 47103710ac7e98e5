"""The run folder's writers: modes follow the umask, half rows are cut, never glued."""

import logging
import os
import stat

from sweep.ledger.rundir import (
    TRAIN_COLUMNS,
    append_rows,
    atomic_write_text,
    cut_half_rows,
    read_csv,
    whole_rows_length,
)


def test_modes_follow_the_umask(tmp_path):
    for mask, mode in ((0o022, 0o644), (0o027, 0o640), (0o002, 0o664)):
        old = os.umask(mask)
        try:
            atomic_write_text(tmp_path / f"f{mask}", "x")
        finally:
            os.umask(old)
        assert stat.S_IMODE((tmp_path / f"f{mask}").stat().st_mode) == mode
    assert not list(tmp_path.glob(".*.tmp"))


def test_whole_rows_prefix():
    data = b"a,b\n1,2\n3,4\n5"
    assert whole_rows_length(data, 2) == len(b"a,b\n1,2\n3,4\n")
    assert whole_rows_length(b"a,b\n1,2\n3\n4,5\n", 2) == len(b"a,b\n1,2\n")  # a short line
    assert whole_rows_length(b"a,b\n", 2) == 4 and whole_rows_length(b"", 2) == 0


def test_half_row_cut_with_a_warning_and_never_glued(tmp_path, caplog):
    path = tmp_path / "train_episodes.csv"
    row = {"step": 10, "episode": 1, "return": 1.5, "length": 10, "wall_time": 0.1}
    append_rows(path, TRAIN_COLUMNS, [row])
    with open(path, "a") as f:
        f.write("20,2,3.")  # a copy cut short
    with caplog.at_level(logging.WARNING, logger="sweep.train"):
        append_rows(path, TRAIN_COLUMNS, [{**row, "step": 30, "episode": 2}])
    assert any(str(path) in r.getMessage() and "half" in r.getMessage() for r in caplog.records)
    assert [r["step"] for r in read_csv(path)] == ["10", "30"]
    assert cut_half_rows(path, TRAIN_COLUMNS) == 0
