"""The lifetime report and the design page in a real browser: headless Chromium (Debian package ``chromium``).

A copy of report.html gets a small probe script in <head> (the report has none) that, after the
load event, writes the number of images, of broken images (not complete or naturalWidth 0),
of script errors and of resources fetched from anywhere but a data: URL into a <div>;
``--dump-dom`` prints the DOM after load and the test reads the probe back. Console errors
are caught from Chromium's own log (``--enable-logging=stderr``): any "Uncaught" line fails.

Chromium is an optional system package: skipped when it is missing. ``.ci/run`` installs it and
names it in ``LIFEPREDICT_CHROMIUM``, so that a browser that is there but broken fails the test;
``.ci/run --without-optional`` sets it empty (the suite without the browser).
"""
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

from lifepredict.calibration.window import WearCalibration
from lifepredict.gears.geometry import load_scene
from lifepredict.report.page import run_demo_report, shipped_calibration_path, shipped_scene_path, write_refusal

PROBE = """<script>
(function () {
  var errors = 0;
  window.addEventListener('error', function () { errors += 1; });
  window.addEventListener('load', function () {
    var imgs = Array.prototype.slice.call(document.images);
    var broken = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); }).length;
    var fetched = performance.getEntriesByType('resource').filter(function (r) {
      return r.name.indexOf('data:') !== 0; }).length;
    var d = document.createElement('div');
    d.id = 'lp-probe';
    d.textContent = 'PROBE images=' + imgs.length + ' broken=' + broken + ' errors=' + errors +
                    ' fetched=' + fetched + ' width=' + Math.min.apply(null, imgs.map(function (i) {
                      return i.naturalWidth; }).concat([1e9]));
    document.body.appendChild(d);
  });
})();
</script>"""


def chromium() -> str:
    """The browser: ``$LIFEPREDICT_CHROMIUM`` if set (empty: none, the suite's run without the
    optional packages; a path that is not there fails), else ``chromium`` on the PATH, else skip."""
    named = os.environ.get("LIFEPREDICT_CHROMIUM")
    if named is not None:
        if not named:
            pytest.skip("LIFEPREDICT_CHROMIUM is empty: run without the optional browser")
        if not os.access(named, os.X_OK):
            pytest.fail(f"LIFEPREDICT_CHROMIUM={named} is not an executable browser")
        return named
    exe = shutil.which("chromium") or ("/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None)
    if exe is None:
        pytest.skip("headless Chromium not installed (/usr/bin/chromium); apt-get install chromium")
    return exe


def render(html_path: Path, tmp: Path) -> tuple[dict, str]:
    """Load a probed copy of ``html_path`` in headless Chromium; the probe's numbers and the log."""
    text = html_path.read_text(encoding="utf-8")
    assert "<script" not in text.lower()          # the report needs no scripts: the probe is ours
    probed = tmp / ("probed-" + html_path.name)
    # In <head>, before anything else runs, so that the error listener sees every script error.
    probed.write_text(text.replace("<head>", "<head>" + PROBE, 1), encoding="utf-8")
    with tempfile.TemporaryDirectory() as profile:
        r = subprocess.run(
            [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0", "--virtual-time-budget=5000",
             "--dump-dom", probed.as_uri()], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    m = re.search(r"PROBE images=(\d+) broken=(\d+) errors=(\d+) fetched=(\d+) width=(\d+)", r.stdout)
    assert m, "the probe did not run (no load event?):\n" + r.stdout[-1000:] + r.stderr[-1000:]
    keys = ("images", "broken", "errors", "fetched", "min_width")
    return dict(zip(keys, map(int, m.groups()))), r.stderr


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    """The demo report (forced, every section filled) and a refusal page, rendered once each."""
    chromium()
    tmp = tmp_path_factory.mktemp("browser")
    run_demo_report(tmp / "demo")
    cal = WearCalibration.load(shipped_calibration_path())
    write_refusal(tmp / "refused", load_scene(shipped_scene_path()), cal,
                  "limiting flank point is outside the calibration window (test message)")
    return {name: (*render(tmp / name / "report.html", tmp / name), tmp / name / "report.html")
            for name in ("demo", "refused")}


@pytest.fixture(scope="module")
def design_page(tmp_path_factory):
    """design.html of a two-key sweep (life map, feasible set, torque capacity), in the same browser."""
    chromium()
    from lifepredict.design.sweep import Target, calibration_from_options, run_design

    tmp = tmp_path_factory.mktemp("browser-design")
    cal = calibration_from_options(None, 1.35e-8, "1:3000,10:2000")
    payload = run_design(shipped_scene_path(), ["scene.face_width_mm=0.4:0.7:3", "operation.input_torque_n_mm=0.3:0.6:2"],
                         cal, tmp / "d", Target(hours=0.4), verify_k=1, method="scaled")
    html = tmp / "d" / "design.html"
    return (*render(html, tmp), html), payload


def test_design_page_loads_in_the_browser(design_page):
    """design.html, like report.html: every image loads, nothing fetched, no script or console error."""
    (probe, log, _), payload = design_page
    assert payload["best"] is not None
    assert probe["images"] >= 3 and probe["broken"] == 0 and probe["min_width"] > 100
    assert probe["fetched"] == 0 and probe["errors"] == 0
    bad = [line for line in log.splitlines() if "Uncaught" in line or ":CONSOLE" in line]
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("name, n_images", [("demo", 5), ("refused", 0)])
def test_every_image_loads_and_nothing_is_fetched(pages, name, n_images):
    probe, _, _ = pages[name]
    assert probe["images"] == n_images        # the five report figures; a refusal has none
    assert probe["broken"] == 0
    if n_images:
        assert probe["min_width"] > 100       # decoded images of real size, not 1-pixel placeholders
    assert probe["fetched"] == 0              # self-contained: no stylesheet, font or image from outside


@pytest.mark.parametrize("name", ["demo", "refused"])
def test_no_script_or_console_error(pages, name):
    probe, log, _ = pages[name]
    assert probe["errors"] == 0
    # The page has no scripts and the probe logs nothing: any console line is a failure.
    bad = [line for line in log.splitlines() if "Uncaught" in line or ":CONSOLE" in line]
    assert not bad, "\n".join(bad)


def test_the_probe_sees_a_broken_image_a_fetch_and_a_script_error(pages, tmp_path):
    """The checks bite: one figure's SVG corrupted, one image from outside, one failing handler."""
    text = pages["demo"][2].read_text(encoding="utf-8")
    svg = re.search(r"data:image/svg\+xml;base64,[A-Za-z0-9+/=]+", text).group(0)  # a whole, valid SVG
    assert text.count("base64,PD94bWwg") == 5  # each figure an XML document: "<?xml "
    text = text.replace("base64,PD94bWwg", "base64,AAAAPD94bWwg", 1)
    text = text.replace("<main>", f"<main><img src='{svg}' onload='no_such_function()'>"
                                  "<img src='https://example.invalid/logo.png'>", 1)
    planted = tmp_path / "planted.html"
    planted.write_text(text, encoding="utf-8")
    probe, log = render(planted, tmp_path)
    assert probe["images"] == 7 and probe["broken"] == 2 and probe["fetched"] == 1 and probe["errors"] == 1
    assert any("Uncaught ReferenceError" in line for line in log.splitlines())
