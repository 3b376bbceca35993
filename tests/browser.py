"""Headless Chromium for the HTML player's tests: find it, and run a copy of a page with a script
appended that works the page's controls, then take a screenshot or read back the page's title.

Chromium runs offline (every host name resolves nowhere) with virtual time, so timers advance
exactly and the page's clock reads that time.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

CANDIDATES = ("chromium-headless-shell", "chromium", "chromium-browser", "google-chrome", "headless_shell")
FLAGS = ["--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--host-resolver-rules=MAP * ~NOTFOUND",
         "--disable-background-networking", "--force-device-scale-factor=1"]  # fmt: skip
# put the canvas at the page's top-left corner, so screenshot pixels are canvas pixels
FLUSH = ('document.body.style.margin="0";document.querySelector("h1").style.display="none";'
         'document.getElementById("stage").style.border="0";')  # fmt: skip


def chromium() -> str | None:
    """The path of a headless Chromium, or ``None``."""
    for name in CANDIDATES:
        found = shutil.which(name)
        if found:
            return found
    return None


def _with_script(page: Path, script: str, flush: bool = True) -> Path:
    """A copy of ``page`` beside it with ``script`` run at the end of its body."""
    out = page.parent / f"{page.stem}-driven.html"
    out.write_text(page.read_text().replace("</body>", f"<script>{FLUSH if flush else ''}{script}</script></body>"))
    return out


def screenshot(page: Path, script: str, out: Path, size: tuple[int, int], budget_ms: int = 1500,
               flush: bool = True) -> Path:  # fmt: skip
    """A PNG of ``page`` after ``script`` ran (the window ``size`` in CSS pixels); ``flush`` puts
    the canvas at the top-left corner (off: the page as a user sees it)."""
    driven = _with_script(page, script, flush)
    exe = chromium()
    assert exe is not None
    subprocess.run([exe, *FLAGS, f"--window-size={size[0]},{size[1]}", f"--screenshot={out}",
                    f"--virtual-time-budget={budget_ms}", driven.as_uri()], check=True, capture_output=True,
                   timeout=120)  # fmt: skip
    return out


def title_after(page: Path, script: str, budget_ms: int = 3000) -> str:
    """The page's ``<title>`` after ``script`` ran and ``budget_ms`` of virtual time passed."""
    driven = _with_script(page, script)
    exe = chromium()
    assert exe is not None
    done = subprocess.run([exe, *FLAGS, f"--virtual-time-budget={budget_ms}", "--dump-dom", driven.as_uri()],
                          check=True, capture_output=True, text=True, timeout=120)  # fmt: skip
    start = done.stdout.index("<title>") + len("<title>")
    return done.stdout[start : done.stdout.index("</title>", start)]
