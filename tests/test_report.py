"""The shareable HTML report: self-contained, tables with units, every image loads."""

import base64
import importlib.util
import re
from html.parser import HTMLParser
from pathlib import Path

import matplotlib.image as mpimg
import pytest
from recording_bar import recording_bar

from suspension_ctrl.cli import main
from suspension_ctrl.controllers import REGISTRY
from suspension_ctrl.report import build_report
from suspension_ctrl.studies.compare import compare_roads

TOOLS = Path(__file__).resolve().parent.parent / "tools" / "check_report.py"


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.imgs, self.headers, self.readings, self.links = [], [], [], []
        self._th = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.imgs.append(a.get("src", ""))
        if tag in ("link", "script") and (a.get("href") or a.get("src")):
            self.links.append(a.get("href") or a.get("src"))
        self._th = tag == "th"
        if tag == "p" and a.get("class") == "reading":
            self.readings.append(tag)

    def handle_data(self, data):
        if self._th and data.strip():
            self.headers.append(data.strip())

    def handle_endtag(self, tag):
        self._th = False


BARS = []  # the progress bars the fixture's report opened


_RecordingBar = recording_bar(BARS)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    with pytest.MonkeyPatch.context() as mp:
        for mod in ("report", "studies.compare", "studies.experiments"):
            mp.setattr(f"suspension_ctrl.{mod}.bar", _RecordingBar)
        return build_report(
            tmp_path_factory.mktemp("rep"), T=1.0, compare_T=1.0, fast=True, progress=True
        )


@pytest.mark.slow
def test_report_shows_each_section_and_the_work_inside_it(report):
    # before: build_report had no progress and 'suspension-ctrl report' was silent for minutes
    by = {b.desc: (b.total, b.n) for b in BARS}
    assert by["report"] == (3, 3)
    assert by["reproduce"][0] == by["reproduce"][1] > 0
    assert by["compare: parameters"][0] == by["compare: parameters"][1] > 1
    # every registered controller on every road of the comparison
    runs = len(REGISTRY) * len(compare_roads(1.0))
    assert by["compare: runs"] == (runs, runs)


@pytest.mark.slow
def test_report_is_self_contained_and_every_image_decodes(report, tmp_path):
    page = _Page()
    page.feed(report.read_text(encoding="utf-8"))
    assert len(page.imgs) >= 5 and not page.links  # nothing fetched from elsewhere
    for k, src in enumerate(page.imgs):
        assert src.startswith("data:image/png;base64,")
        png = tmp_path / f"{k}.png"
        png.write_bytes(base64.b64decode(src.split(",", 1)[1]))
        img = mpimg.imread(png)  # a real PNG, not a placeholder
        assert img.shape[0] > 100 and img.shape[1] > 100
    assert len(page.readings) == 3  # one reading per section


@pytest.mark.slow
def test_report_tables_carry_units(report):
    page = _Page()
    page.feed(report.read_text(encoding="utf-8"))
    metric_headers = [h for h in page.headers if h.startswith(("peak_", "rms_", "wk_"))]
    assert metric_headers and all(re.search(r"\[.+\]$", h) for h in metric_headers)
    assert any("[m/s^2]" in h for h in page.headers)


def _checker():
    spec = importlib.util.spec_from_file_location("check_report", TOOLS)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_report_opens_in_headless_chromium_with_every_image(report, tmp_path):
    mod = _checker()
    if mod.browser() is None:
        pytest.skip(
            "Chromium is not installed (apt-get install chromium); "
            "tools/check_report.py runs the same check"
        )
    loaded, total = mod.check(report)
    assert total >= 5 and loaded == total
    # and the check does see a broken image
    broken = tmp_path / "broken.html"
    broken.write_text(
        report.read_text().replace("data:image/png;base64,iVBOR", "data:image/png;base64,XXXX", 1)
    )
    loaded, total = mod.check(broken)
    assert loaded == total - 1


def test_report_command(tmp_path, capsys, monkeypatch):
    import suspension_ctrl.report as rep

    calls = {}

    def fake(out, **kw):
        calls.update(kw)
        p = Path(out) / "report.html"
        p.write_text("<html></html>")
        return p

    monkeypatch.setattr(rep, "build_report", fake)
    assert main(["report", "--out", str(tmp_path), "--fast", "--T", "2"]) == 0
    assert calls == {"T": 2.0, "compare_T": 10.0, "fast": True, "progress": True}
    assert main(["report", "--out", str(tmp_path), "--quiet"]) == 0
    assert calls["progress"] is False
    assert "report.html" in capsys.readouterr().out
    assert main(["report", "--out", str(tmp_path), "--T", "-1"]) == 2
    assert "--T must be a positive number" in capsys.readouterr().err


def _run_checker(*args, path_env=None):
    import os
    import subprocess
    import sys

    env = dict(os.environ, PATH=path_env if path_env is not None else os.environ["PATH"])
    return subprocess.run(
        [sys.executable, str(TOOLS), *args], capture_output=True, text=True, env=env, timeout=60
    )


@pytest.mark.parametrize(
    "args, match",
    [
        ((), r"^usage: python tools/check_report.py REPORT.html"),
        (
            ("/no/such/report.html",),
            r"^check_report: error: /no/such/report.html is not found; "
            r"pass the report.html",
        ),
        (("a.html", "b.html"), r"^usage: "),
    ],
)
def test_check_report_without_a_page_says_so_in_one_line(args, match):
    # before: exit 1 (usage) or a FileNotFoundError traceback
    res = _run_checker(*args)
    assert res.returncode == 2 and res.stdout == ""
    assert re.search(match, res.stderr) and res.stderr.count("\n") == 1


def test_check_report_without_chromium_says_how_to_install_it(tmp_path):
    # before: a RuntimeError traceback
    page = tmp_path / "report.html"
    page.write_text("<html><body><img src='x.png'></body></html>")
    res = _run_checker(str(page), path_env=str(tmp_path))  # no browser on this PATH
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr == (
        "check_report: error: Chromium is not installed (none of chromium, "
        "chromium-browser, google-chrome is on PATH); install it with "
        "'apt-get install chromium' and run again.\n"
    )
