"""Open a report in headless Chromium and check that every image loaded.

    python tools/check_report.py report/report.html

Copies the page, appends a script that counts the images the browser decoded
(``complete`` and ``naturalWidth > 0``) into the page title after the load event, and
reads the title from ``chromium --headless --dump-dom``. Exit 0 only if every image
loaded. Needs Debian's ``chromium`` (``apt-get install chromium``).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

PROBE = """<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; });
  document.title = 'IMAGES ' + ok.length + '/' + imgs.length;
});
</script></body>"""


def browser() -> str | None:
    """Path of a Chromium executable, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def check(path: str | Path, exe: str | None = None, timeout: float = 60.0) -> tuple[int, int]:
    """``(loaded, total)`` images of the page as headless Chromium renders it."""
    exe = exe or browser()
    if exe is None:
        raise RuntimeError("no Chromium found; install it (apt-get install chromium)")
    page = Path(path).read_text(encoding="utf-8")
    if "</body>" not in page:
        raise ValueError(f"{path} has no </body>; is it an HTML page?")
    with tempfile.TemporaryDirectory() as tmp:
        probe = Path(tmp) / "probe.html"
        probe.write_text(page.replace("</body>", PROBE, 1), encoding="utf-8")
        out = subprocess.run(
            [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
             f"--user-data-dir={tmp}/profile", "--virtual-time-budget=10000", "--dump-dom",
             probe.as_uri()], capture_output=True, text=True, timeout=timeout, check=False)
    m = re.search(r"<title>IMAGES (\d+)/(\d+)</title>", out.stdout)
    if m is None:
        raise RuntimeError(f"Chromium did not run the probe (exit {out.returncode}): "
                           f"{out.stderr.strip()[-300:]}")
    return int(m.group(1)), int(m.group(2))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python tools/check_report.py REPORT.html")
    loaded, total = check(sys.argv[1])
    print(f"{loaded}/{total} images loaded in headless Chromium")
    sys.exit(0 if total > 0 and loaded == total else 1)
