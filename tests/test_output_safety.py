"""Writes never replace what they write to: a symlink is written through to the file it points to, a device
or FIFO gets the bytes written into it (``/dev/full`` is an output error, exit 8), a folder is refused.
"""

from __future__ import annotations

import json
import os
import select
import stat
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import pytest

from cpqplan.errors import OutputError
from cpqplan.writing import save_figure, write_json
from test_cli_files import run, text

CPQPLAN = Path(sys.executable).with_name("cpqplan")
DEV_FULL = Path("/dev/full")
# skipped only where there is none: a /dev/full that is not a device (replaced by a regular file) fails
needs_dev_full = pytest.mark.skipif(not DEV_FULL.exists(), reason="no /dev/full here")


def is_plan(raw: str | bytes) -> bool:
    return json.loads(raw)["format"] == "cpqplan.plan"


@pytest.fixture
def scratch(tmp_path, monkeypatch) -> Path:
    """The temporary folder a write through a device renders into, so a test can see it is left empty."""
    folder = tmp_path / "scratch"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    return folder


class Reader(threading.Thread):
    """Reads a FIFO to its end, as `cat FIFO` would. Its end is open before the constructor returns (so a
    writer finds a reader at once), non-blocking, and polled: on Linux a FIFO reports its end (POLLHUP) only
    after a writer came and left."""

    def __init__(self, fifo: Path) -> None:
        super().__init__(daemon=True)
        self.fd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
        self.data = b""
        self.start()

    def run(self) -> None:
        poller = select.poll()
        poller.register(self.fd, select.POLLIN)
        while poller.poll(30_000) and (chunk := os.read(self.fd, 1 << 16)):
            self.data += chunk
        os.close(self.fd)

    def result(self) -> bytes:
        self.join(timeout=60)
        assert not self.is_alive(), "the FIFO was never closed"
        return self.data


@pytest.fixture
def fifo(tmp_path) -> Path:
    path = tmp_path / "plan.fifo"
    os.mkfifo(path)
    return path


@needs_dev_full
@pytest.mark.parametrize("args", [
    ["plan", "bathtub", "--out", "/dev/full"],
    ["generate", "tanks", "3", "-o", "/dev/full"],
    ["sweep", "bathtub", "--horizons", "1:2", "--jobs", "1", "--executor", "serial", "--csv", "/dev/full"],
    ["sweep", "bathtub", "--horizons", "1:2", "--jobs", "1", "--executor", "serial", "--plot", "/dev/full"],
])
def test_a_full_device_is_an_output_error_and_stays_a_device(scratch, args):
    result = run(*args)
    assert result.exit_code == 8
    assert "output error: /dev/full: No space left on device" in " ".join(result.stderr.split())
    assert stat.S_ISCHR(os.stat(DEV_FULL).st_mode)
    assert not [name for name in os.listdir("/dev") if name.startswith(".full")]
    assert list(scratch.iterdir()) == []


def test_a_fifo_with_a_reader_gets_the_plan_and_stays_a_fifo(fifo):
    reader = Reader(fifo)
    assert run("plan", "bathtub", "--out", str(fifo)).exit_code == 0
    assert is_plan(reader.result())
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_a_fifo_nobody_reads_fails_at_once_instead_of_hanging(fifo):
    done = subprocess.run([CPQPLAN, "plan", "bathtub", "--out", str(fifo)], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 8
    assert f"{fifo}: nobody is reading the FIFO" in " ".join(done.stderr.split())
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_dev_stdout_works_as_in_other_unix_tools():
    done = subprocess.run([CPQPLAN, "plan", "bathtub", "--json", "--out", "/dev/stdout"], capture_output=True,
                          timeout=60)
    assert done.returncode == 0
    # --json prints the plan and --out writes it again, through the same pipe
    assert done.stdout.count(b'"format": "cpqplan.plan"') == 2


@pytest.mark.parametrize("dangling", [False, True])
def test_a_symlink_is_written_through_and_stays_a_link(tmp_path, dangling):
    real, link = tmp_path / "real.json", tmp_path / "link.json"
    if not dangling:
        real.write_text("old\n")
    link.symlink_to(real.name)  # relative, as `ln -s real.json link.json` makes it
    assert run("plan", "bathtub", "--out", str(link)).exit_code == 0
    assert link.is_symlink() and os.readlink(link) == real.name
    assert is_plan(real.read_text())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.json", "real.json"]


def test_a_folder_or_a_link_to_one_is_refused_before_any_work_and_left_alone(tmp_path):
    folder = tmp_path / "folder"
    folder.mkdir()
    (folder / "mine.txt").write_text("mine\n")
    (tmp_path / "link").symlink_to(folder)
    for target in (folder, tmp_path / "link"):
        result = run("plan", "bathtub", "--out", str(target))
        assert result.exit_code == 2 and "is a folder: give a file name" in text(result)
        assert "SOLVED" not in result.output
    assert [p.name for p in folder.iterdir()] == ["mine.txt"]
    assert (tmp_path / "link").is_symlink()


# --- the library, which every writer goes through -----------------------------------------------------

@needs_dev_full
def test_writing_to_a_full_device_raises_an_output_error_and_leaves_nothing(scratch):
    with pytest.raises(OutputError, match="/dev/full: No space left on device"):
        write_json(DEV_FULL, {"a": 1})
    with pytest.raises(OutputError, match="/dev/full: No space left on device"):
        save_figure(_figure(), DEV_FULL, dpi=20)
    assert stat.S_ISCHR(os.stat(DEV_FULL).st_mode)
    assert list(scratch.iterdir()) == []


def test_writing_to_a_fifo_writes_through_or_fails_without_a_reader(fifo, scratch):
    reader = Reader(fifo)
    write_json(fifo, {"a": 1})
    assert json.loads(reader.result()) == {"a": 1}
    with pytest.raises(OutputError, match="nobody is reading the FIFO"):
        write_json(fifo, {"a": 2})
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert list(scratch.iterdir()) == []


def test_writing_to_a_symlink_writes_the_file_it_points_to(tmp_path):
    real, link = tmp_path / "sub" / "real.json", tmp_path / "link.json"
    real.parent.mkdir()
    link.symlink_to(real)  # dangling: real.json is made
    write_json(link, {"a": 1})
    write_json(link, {"a": 2})  # and then replaced, the link kept
    assert link.is_symlink() and json.loads(real.read_text()) == {"a": 2}
    assert [p.name for p in real.parent.iterdir()] == ["real.json"]
    figure_link = tmp_path / "plot.png"
    figure_link.symlink_to(real.with_suffix(".png"))
    save_figure(_figure(), figure_link, dpi=20)
    assert figure_link.is_symlink() and real.with_suffix(".png").read_bytes()[:4] == b"\x89PNG"


def test_writing_to_a_folder_raises_an_output_error(tmp_path):
    with pytest.raises(OutputError, match="is a folder, not a file"):
        write_json(tmp_path, {"a": 1})
    assert list(tmp_path.iterdir()) == []


def _figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots()[0]
