"""The HTML player with hostile names (issue 25): no text a clip carries (its name, joint labels)
runs as script or ends the page's data early; the page is filled in one pass; the player plays."""

from __future__ import annotations

import json
import re
from pathlib import Path

import browser
import pytest
from click.testing import CliRunner

from animcli.cli.main import cli
from animcli.formats.html_player import fill, script_json

needs_browser = pytest.mark.skipif(browser.chromium() is None, reason="no headless Chromium on this machine")

HOSTILE = [
    "<img src=x onerror=window.pwned=1>",
    "<!--<script>",
    "</script><script>window.pwned=1</script>",
    "x __DATA__ __TITLE__ __W__",
    "\u2028\u2029 & ' \" <b>",
    "</title><script>window.pwned=1</script>",
]


def _clip(tmp_path: Path) -> Path:
    joints = "\n".join(f"      j{i}: {{translate: [{i}, 1], label: {json.dumps(text)}, draw: [[0, 0], [0, 1]]}}"
                       for i, text in enumerate(HOSTILE))  # fmt: skip
    text = f"""animcli: 1
name: {json.dumps("x __DATA__ " + HOSTILE[0] + HOSTILE[2])}
fps: 10
channels:
  a: {{keys: [[0, 0], [2, 90]]}}
skeleton:
  root:
    rotate: a
    children:
{joints}
"""
    path = tmp_path / "hostile.yaml"
    path.write_text(text)
    return path


def test_the_page_is_filled_in_one_pass_and_its_data_cannot_end_the_script() -> None:
    page = fill("<title>__TITLE__</title><script>__DATA__</script><b>__W__x__H__</b>", "x __DATA__ <i>",
                {"t": "</script><!--<script>__TITLE__\u2028"}, (3, 4))  # fmt: skip
    assert page.startswith("<title>x __DATA__ &lt;i&gt;</title>")
    script = page[page.index("<script>") + 8 : page.rindex("</script>")]
    assert "<" not in script and ">" not in script and "\u2028" not in script
    assert json.loads(script) == {"t": "</script><!--<script>__TITLE__\u2028"}
    assert page.endswith("<b>3x4</b>")
    assert json.loads(script_json(HOSTILE)) == HOSTILE


def test_a_rendered_page_holds_its_data_whole(tmp_path: Path) -> None:
    page = tmp_path / "p.html"
    result = CliRunner().invoke(cli, ["render", str(_clip(tmp_path)), "-o", str(page)])
    assert result.exit_code == 0, result.output
    html = page.read_text()
    data = re.search(r'<script id="data" type="application/json">(.*?)</script>', html, re.S)
    assert data is not None
    labels = [it["t"] for it in json.loads(data.group(1))["items"] if "t" in it]
    assert sorted(labels) == sorted(HOSTILE)
    assert html.count("<script") == 2  # the data and the player: nothing a name holds opens a third


@needs_browser
def test_hostile_names_run_no_script_and_the_player_still_plays(tmp_path: Path) -> None:
    page = tmp_path / "p.html"
    result = CliRunner().invoke(cli, ["render", str(_clip(tmp_path)), "-o", str(page)])
    assert result.exit_code == 0, result.output
    script = ('document.getElementById("play").click();'
              'setTimeout(()=>{document.title=(window.pwned?"PWNED ":"safe ")+'
              'document.getElementById("clock").textContent;},1000);')  # fmt: skip
    title = browser.title_after(page, script)
    assert title.startswith("safe "), title
    frame = int(re.search(r"frame (\d+) of", title).group(1))  # type: ignore[union-attr]
    assert frame > 3, title  # it played
