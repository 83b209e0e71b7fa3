"""`suspviz report --format html` as a reviewer opens it: headless Chromium loads the page,
its console stays silent, every stage has its figures as SVG in the browser's DOM, the page
refers to nothing on a network, and the screenshot shows drawn figures."""

import os
import re
import shutil
import subprocess
import tempfile
from html.parser import HTMLParser
from pathlib import Path

import pytest
from PIL import Image

from conftest import report_json, suspviz

# Figures per section: Index1-7 and the frequencies per stage; the transmissibility of the design.
FIGURES_PER_STAGE = 2
FIGURES_IN_DESIGN = 1
# The first speed's colour in every figure (src/report/html.rs SPEED_COLORS[0]).
FIRST_SPEED_RGB = (31, 119, 180)
WINDOW = "1280,4000"


def chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        pytest.fail(
            "chromium is not installed, so the HTML report cannot be checked in a browser: "
            "scripts/test installs it with apt-get as root; install the Debian package 'chromium'"
        )
    return exe


def browse(page: Path, *action: str) -> subprocess.CompletedProcess:
    """One headless Chromium run on a local file, with a fresh profile and no network services."""
    with tempfile.TemporaryDirectory() as profile:
        cmd = [
            chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            # Nothing resolves: a reference to a host could not load even if one slipped in.
            "--host-resolver-rules=MAP * ~NOTFOUND",
            f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0", f"--window-size={WINDOW}",
            *action, page.resolve().as_uri(),
        ]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, f"chromium failed ({p.returncode}):\n{p.stderr[-3000:]}"
    return p


def console_messages(stderr: str) -> list[str]:
    """The page's console output as Chromium logs it (`...:CONSOLE(1)] "msg", source: ...` or
    `...:CONSOLE:1] ...`). The page has no scripts, so any line at all is a fault; this build
    logs every console level as INFO, so the level cannot be told apart anyway."""
    return [line for line in stderr.splitlines() if re.search(r":CONSOLE[(:]\d*\)?\]", line)]


class Sections(HTMLParser):
    """<svg> elements per <section data-stage=...>, and every src/href value."""

    def __init__(self):
        super().__init__()
        self.current = None
        self.svgs: dict[str, int] = {}
        self.order: list[str] = []
        self.drawn: dict[str, int] = {}
        self.refs: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for k in ("src", "href", "xlink:href", "action", "poster", "data"):
            if k in a and a[k] is not None:
                self.refs.append(a[k])
        if tag == "section" and "data-stage" in a:
            self.current = a["data-stage"]
            self.order.append(self.current)
            self.svgs.setdefault(self.current, 0)
            self.drawn.setdefault(self.current, 0)
        elif tag == "svg" and self.current is not None:
            self.svgs[self.current] += 1
        elif tag in ("polyline", "path", "circle", "rect", "polygon", "line") and self.current is not None:
            self.drawn[self.current] += 1

    def handle_endtag(self, tag):
        if tag == "section":
            self.current = None


@pytest.fixture(scope="module")
def page(c_grade, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("html") / "report.html"
    subprocess.run([suspviz(), "report", str(c_grade), "--format", "html", "-o", str(out)], check=True)
    return out


def test_console_check_catches_a_script_error(tmp_path):
    """The console check is not blind: a page with a script error is caught."""
    bad = tmp_path / "bad.html"
    bad.write_text("<!DOCTYPE html><html><body><p>x</p><script>undefinedFunction();</script></body></html>")
    msgs = console_messages(browse(bad, "--dump-dom").stderr)
    assert any("undefinedFunction" in m for m in msgs), f"the deliberate script error was not seen: {msgs}"


def test_page_loads_without_console_errors(page):
    p = browse(page, "--dump-dom")
    assert console_messages(p.stderr) == [], console_messages(p.stderr)
    assert "</html>" in p.stdout and "Suspension matching report" in p.stdout


def test_every_stage_has_its_figures_in_the_dom(page, c_grade):
    stages = [s["stage"] for s in report_json(c_grade)["stages"]]
    dom = Sections()
    dom.feed(browse(page, "--dump-dom").stdout)
    assert dom.order == stages + ["design-summary"], dom.order
    for s in stages:
        assert dom.svgs[s] == FIGURES_PER_STAGE, f"stage {s}: {dom.svgs[s]} <svg>, expected {FIGURES_PER_STAGE}"
        # Seven panels of curves, bands and markers: far more than a few empty frames.
        assert dom.drawn[s] > 200, f"stage {s}: only {dom.drawn[s]} drawn elements"
    assert dom.svgs["design-summary"] == FIGURES_IN_DESIGN
    assert dom.drawn["design-summary"] > 20


def test_page_refers_to_no_network(page):
    text = page.read_text()
    dom = Sections()
    dom.feed(text)
    assert not [r for r in dom.refs if not r.startswith("#")], f"the page loads something: {dom.refs}"
    assert not re.search(r"https?://", text), re.search(r".{40}https?://.{40}", text)
    assert not re.search(r"<script|<link|<img|<iframe|@import|url\(", text, re.I)


def test_screenshot_shows_the_figures(page):
    shot = Path(os.environ.get("CARGO_TARGET_DIR", Path.home() / ".cache/suspviz/target")) / "test-artifacts" / "report.png"
    shot.parent.mkdir(parents=True, exist_ok=True)
    shot.unlink(missing_ok=True)
    browse(page, f"--screenshot={shot}")
    print(f"screenshot of the HTML report: {shot}")
    im = Image.open(shot).convert("RGB")
    assert im.size == tuple(int(v) for v in WINDOW.split(","))
    small = im.resize((im.width // 2, im.height // 2), Image.NEAREST)
    data = small.tobytes()
    pixels = [tuple(data[i : i + 3]) for i in range(0, len(data), 3)]
    non_white = sum(1 for p in pixels if sum(p) < 720) / len(pixels)
    colours = len(set(pixels))
    assert non_white > 0.05, f"only {non_white:.1%} of the page is drawn on"
    assert colours > 200, f"only {colours} distinct colours: no figures?"
    # The first speed's curves are drawn, not just frames and text.
    blue = sum(1 for p in pixels if all(abs(a - b) < 30 for a, b in zip(p, FIRST_SPEED_RGB)))
    assert blue > 500, f"{blue} pixels of the first speed's colour"
