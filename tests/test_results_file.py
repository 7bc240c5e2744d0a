"""``--out`` of the benchmarks: a results file is checked before the run that fills it."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from topoctl.arguments import results_file


def test_a_file_to_be_made_or_replaced_is_taken(tmp_path: Path) -> None:
    assert results_file(str(tmp_path / "new" / "deeper" / "milp.json")).name == "milp.json"
    old = tmp_path / "old.json"
    old.write_text('{"earlier": true}')
    assert results_file(str(old)) == old
    assert old.read_text() == '{"earlier": true}'  # the look changed nothing
    assert not (tmp_path / "new").exists()  # nor made a folder


@pytest.mark.parametrize(
    ("name", "said"),
    [
        ("folder", "it is a folder"),
        # Path() drops the slash: "results/" was written as a file named results
        ("meant/", "names a folder"),
        ("taken/inside.json", "is not a folder"),
        # written through the link, into a folder that is not there: lost after the run
        ("dangling.json", "in no folder"),
        (" ", "an empty file name"),
    ],
)
def test_a_path_that_cannot_take_the_results_is_refused(
    tmp_path: Path, name: str, said: str
) -> None:
    (tmp_path / "folder").mkdir()
    (tmp_path / "taken").write_text("a file")
    (tmp_path / "dangling.json").symlink_to(tmp_path / "missing" / "x.json")
    text = name if name == " " else f"{tmp_path}/{name}"
    with pytest.raises(argparse.ArgumentTypeError, match=said):
        results_file(text)
