"""Broken and hostile clips through every command: success, or one clean error line, nothing else.

About 30 s in ``make test``; ``make fuzz`` sets ANIMCLI_FUZZ_EXAMPLES for a long run.
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

import animcli
from animcli.cli.main import main

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
BASES = [p.read_text() for p in sorted([*EXAMPLES.glob("*.yaml"), *EXAMPLES.glob("*.json")])]
EXAMPLE_COUNT = int(os.environ.get("ANIMCLI_FUZZ_EXAMPLES", "1000"))
FOLDER = tempfile.mkdtemp(prefix="animcli-fuzz-")

TOKENS = ["nan", ".nan", ".inf", "-.inf", "1e308", "-1e308", "1e-320", "0", "-0", "1e9", "1e-9", "[]", "{}",
          "~", "''", "[1, 2, 3, 4, 5]", "{t: 0}", "&x 1", "*x", "!!python/object:os.system", "!!binary aGk=",
          "!custom 1", "[[[[[[[[]]]]]]]]", "true", "yes", "ZYX", "squad", "bezier", "cycle", "'#zz'", "-1",
          "3.0e+400", "0x1F", "'1'", "\"\\x00\""]  # fmt: skip


@st.composite
def mutated(draw: st.DrawFn) -> bytes:
    lines = draw(st.sampled_from(BASES)).splitlines()
    for _ in range(draw(st.integers(1, 5))):
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "token", "indent", "bytes", "nest", "alias"]))
        i = draw(st.integers(0, len(lines) - 1))
        j = draw(st.integers(0, len(lines) - 1))
        if op == "delete" and len(lines) > 1:
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[j])
        elif op == "swap":
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "token":
            head, sep, _ = lines[i].rpartition(" ")
            lines[i] = (head + sep if sep else "") + draw(st.sampled_from(TOKENS))
        elif op == "indent":
            lines[i] = " " * draw(st.integers(0, 12)) + lines[i].lstrip()
        elif op == "nest":
            depth = draw(st.integers(1, 200))
            lines[i] = lines[i] + " " + "[" * depth + "]" * depth
        elif op == "alias":
            lines.insert(0, "a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1]")
            for k in range(1, draw(st.integers(2, 9))):
                lines.insert(k, f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 8) + "]")
        else:
            raw = draw(st.binary(min_size=1, max_size=8))
            text = "\n".join(lines).encode()
            k = draw(st.integers(0, len(text)))
            return text[:k] + raw + text[k:]
    return "\n".join(lines).encode()


def run(*args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    code = 0
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(list(args))
        except SystemExit as exc:
            code = int(exc.code or 0)
    return code, out.getvalue(), err.getvalue()


COMMANDS = [
    ("interpolate", ["--samples", "7", "-o", "{out}.csv"]),
    ("interpolate", ["--rotations", "euler:ZYX", "--derivative", "--joints", "--format", "json"]),
    ("interpolate", ["--fps", "5"]),
    ("check", []),
    ("plot", ["-o", "{out}.png", "--size", "160x120", "--velocity"]),
    ("render", ["-o", "{out}.gif", "--size", "48x48", "--fps", "2", "--max-frames", "40"]),
]


@settings(max_examples=EXAMPLE_COUNT, deadline=None, suppress_health_check=[HealthCheck.too_slow], database=None)
@given(mutated(), st.integers(0, len(COMMANDS) - 1))
@seed(int(os.environ.get("ANIMCLI_FUZZ_SEED", "20261213")))
def test_mutated_clips_fail_cleanly(data, which):
    path = os.path.join(FOLDER, "clip.yaml")
    with open(path, "wb") as fh:
        fh.write(data)
    try:
        animcli.loads(data)
        loadable = True
    except animcli.ClipError:
        loadable = False
    command, extra = COMMANDS[which]
    out = os.path.join(FOLDER, "out")
    code, stdout, stderr = run(command, path, *[a.format(out=out) for a in extra])
    assert "Traceback" not in stderr and "internal error" not in stderr, stderr
    if code == 0:
        assert all(line.startswith("animcli: ") for line in stderr.splitlines())
    else:
        assert code == 1, (code, stderr)
        lines = [ln for ln in stderr.splitlines() if not ln.startswith("animcli: warning:")]
        assert len(lines) == 1 and lines[0].startswith("animcli: error: "), stderr
        assert stdout == "" or command == "check"
    if not loadable and command != "plot":  # plot may read a mutated clip as a sample table
        assert code == 1, "a clip the loader refuses is refused by every command"
    assert not [n for n in os.listdir(FOLDER) if n.startswith(".animcli-")]


def test_billion_laughs_is_refused_quickly():
    lines = ["a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    lines += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 10) + "]" for k in range(1, 10)]
    with open(os.path.join(FOLDER, "bomb.yaml"), "w") as fh:
        fh.write("\n".join(lines) + "\nchannels: {x: {keys: [[0, 1]]}}\n")
    code, _, stderr = run("check", os.path.join(FOLDER, "bomb.yaml"))
    assert code == 1 and "alias bomb" in stderr


def test_deep_nesting_and_tags_are_refused():
    for text in ("channels: " + "[" * 5000 + "]" * 5000, "x:\n" + "".join(" " * i + "- \n" for i in range(3000)),
                 "channels: !!python/name:os.system x"):  # fmt: skip
        with open(os.path.join(FOLDER, "deep.yaml"), "w") as fh:
            fh.write(text)
        code, _, stderr = run("check", os.path.join(FOLDER, "deep.yaml"))
        assert code == 1 and len(stderr.splitlines()) == 1, stderr


def test_random_bytes_and_non_utf8():
    rng = np.random.default_rng(3)
    for _ in range(30):
        data = rng.integers(0, 256, rng.integers(1, 400)).astype(np.uint8).tobytes()
        try:
            animcli.loads(data)
        except animcli.ClipError:
            pass
    with pytest.raises(animcli.ClipError) as err:
        animcli.loads(b"channels: {x: {keys: [[0, \xff]]}}")
    assert "UTF-8" in err.value.message and err.value.line == 1
