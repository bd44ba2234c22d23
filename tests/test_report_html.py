"""report.html: one self-contained page per run, checked in a real headless browser where one is installed."""

from __future__ import annotations

import html
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from typer.testing import CliRunner

from cpqplan_cli.app import app

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# the flags the machine's closed network needs (no background connections), and a fresh profile
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run", "--enable-logging=stderr", "--v=0"]


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("run")
    result = CliRunner().invoke(app, ["run", "bathtub", "--set", "tub_height=0.4m", "--out", str(out)],
                                catch_exceptions=False)
    assert result.exit_code == 0
    return out / "report.html"


def test_the_page_holds_everything_itself(report):
    text = report.read_text()
    assert "report.html" in (report.parent / "summary.json").read_text()
    # no reference to the network or to another file: every picture is a data: URI
    assert not re.search(r"""(src|href)=["'](?!data:)""", text)
    assert "http://" not in text and "https://" not in text
    assert text.count('src="data:image/png;base64,') == 1  # the plan's plot (bathtub has no simulator)
    # what made it, the parameters with their units, the plan's states and the refinement's diagnosis
    assert "cpqplan run bathtub --set tub_height=0.4m --out" in html.unescape(text)
    assert "<td>tub_height</td><td>40 cm</td><td>yes</td>" in text
    assert "level=top/std" in text and "the rates do not agree with distance over duration" in text


@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium (Debian's package chromium) to load the page in")
def test_the_page_loads_in_chromium_without_console_errors(report, tmp_path):
    done = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={tmp_path / 'profile'}", "--dump-dom",
                           report.as_uri()], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0
    console = [line for line in done.stderr.splitlines() if ":CONSOLE" in line]
    assert console == []
    dom = done.stdout
    states = re.search(r'<table id="states">(.*?)</table>', dom, re.S)
    assert states is not None and states.group(1).count("<tr>") == 1 + 3  # a heading and the plan's 3 states
    assert "bathtub, scenario fill" in dom
