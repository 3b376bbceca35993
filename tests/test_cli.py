"""The command line: data on stdout, one error line on stderr, exit codes, atomic files, pipes."""

from __future__ import annotations

import csv
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import animcli
from animcli.cli.main import cli

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "arm.yaml"
CLIP = """\
name: demo
fps: 4
channels:
  x: {interp: catmull-rom, keys: [[0, 0], [1, 10], [2, 0]]}
  v: {keys: [[0, [0, 1]], [2, [2, 3]]]}
  r:
    interp: slerp
    keys:
      - {t: 0, quat: [1, 0, 0, 0]}
      - {t: 2, euler: [90, 0, 0]}
"""


def run(args, input=None):
    runner = CliRunner()
    result = runner.invoke(cli, args, input=input, catch_exceptions=False, standalone_mode=False)
    return result


def animcli_process(*args, input=None):
    cmd = [sys.executable, "-c", "from animcli.cli import main; main()", *args]
    return subprocess.run(cmd, input=input, capture_output=True, text=True, timeout=60)


@pytest.fixture
def clip_file(tmp_path):
    p = tmp_path / "demo.yaml"
    p.write_text(CLIP)
    return p


def read_csv(text):
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], np.array(rows[1:], dtype=float)


def test_default_grid_and_columns(clip_file):
    r = run(["interpolate", str(clip_file)])
    assert r.exit_code == 0
    header, data = read_csv(r.stdout)
    assert header == ["t", "x", "v.0", "v.1", "r.w", "r.x", "r.y", "r.z"]
    np.testing.assert_array_equal(data[:, 0], np.arange(9) / 4)
    assert data[-1, 0] == 2.0
    clip = animcli.loads(CLIP)
    np.testing.assert_array_equal(data[:, 1], clip.sample(data[:, 0])["x"])  # exact round trip


def test_last_sample_is_exactly_end(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("fps: 30\nend: 1.01\nchannels: {x: {keys: [[0, 0], [2, 1]]}}")
    _, data = read_csv(run(["interpolate", str(p)]).stdout)
    assert data[-1, 0] == 1.01 and data[-2, 0] == 1.0
    _, data = read_csv(run(["interpolate", str(p), "--fps", "10", "--start", "0.1", "--end", "0.3"]).stdout)
    assert list(data[:, 0]) == [*[0.1, 0.2, 0.30000000000000004][:2], 0.3]


@pytest.mark.parametrize(
    "args, times",
    [
        (["--samples", "5"], [0, 0.5, 1, 1.5, 2]),
        (["--times", "0.25,1,3"], [0.25, 1, 3]),
        (["--step", "0.5", "--start", "1"], [1, 1.5, 2]),
        (["--fps", "1"], [0, 1, 2]),
    ],
)
def test_time_flags(clip_file, args, times):
    _, data = read_csv(run(["interpolate", str(clip_file), *args]).stdout)
    np.testing.assert_allclose(data[:, 0], times)


def test_formats_precision_channels(clip_file):
    tsv = run(["interpolate", str(clip_file), "--format", "tsv", "--samples", "3"]).stdout
    assert tsv.splitlines()[0].split("\t")[:2] == ["t", "x"]
    js = json.loads(run(["interpolate", str(clip_file), "--format", "json", "--samples", "3"]).stdout)
    assert list(js)[:3] == ["t", "x", "v.0"] and js["t"] == [0.0, 1.0, 2.0]
    short = run(["interpolate", str(clip_file), "--precision", "3", "--samples", "3", "--channels", "r,x"]).stdout
    header, _data = read_csv(short)
    assert header == ["t", "x", "r.w", "r.x", "r.y", "r.z"]
    assert "0.924" in short and "0.9238795" not in short


def test_rotation_representations(clip_file):
    for rep, cols in [("matrix", 9), ("rotvec", 3), ("axis-angle", 4), ("euler:xyz", 3), ("rpy", 3)]:
        header, data = read_csv(run(["interpolate", str(clip_file), "--rotations", rep, "--channels", "r",
                                     "--samples", "3"]).stdout)  # fmt: skip
        assert len(header) == 1 + cols
    _, data = read_csv(run(["interpolate", str(clip_file), "--rotations", "euler:ZYX", "--channels", "r",
                            "--samples", "3"]).stdout)  # fmt: skip
    np.testing.assert_allclose(data[:, 1], [0, 45, 90], atol=1e-12)  # in the clip's degrees


def test_derivative_columns(clip_file):
    header, data = read_csv(run(["interpolate", str(clip_file), "--derivative", "--times", "0.5,1.5"]).stdout)
    assert header[-6:] == ["x.d", "v.0.d", "v.1.d", "r.wx", "r.wy", "r.wz"]
    np.testing.assert_allclose(data[:, header.index("r.wz")], 45.0)  # degrees per second
    np.testing.assert_allclose(data[:, header.index("v.0.d")], 1.0)


def test_quaternion_columns_are_sign_continuous(tmp_path):
    p = tmp_path / "spin.yaml"
    p.write_text(
        "channels:\n  r: {keys: [{t: 0, axis: [0,0,1], angle: 0}, {t: 1, axis: [0,0,1], angle: 170},"
        " {t: 2, axis: [0,0,1], angle: 340}, {t: 3, axis: [0,0,1], angle: 150}]}"
    )
    _, data = read_csv(run(["interpolate", str(p), "--samples", "301"]).stdout)
    q = data[:, 1:5]
    assert np.all(np.sum(q[1:] * q[:-1], axis=1) > 0)


def test_atomic_output_and_input_protection(clip_file, tmp_path):
    out = tmp_path / "out.csv"
    assert run(["interpolate", str(clip_file), "-o", str(out)]).exit_code == 0
    assert out.read_text().startswith("t,x")
    out.write_text("precious")
    bad = tmp_path / "bad.yaml"
    bad.write_text("channels: {x: {keys: [[0, 0], [0, 1]]}}")
    p = animcli_process("interpolate", str(bad), "-o", str(out))
    assert p.returncode == 1 and out.read_text() == "precious"
    assert [f for f in os.listdir(tmp_path) if f.startswith(".animcli-")] == []
    p = animcli_process("interpolate", str(clip_file), "-o", str(clip_file))
    assert p.returncode == 2 and clip_file.read_text() == CLIP
    p = animcli_process("interpolate", str(clip_file), "-o", str(tmp_path / "missing" / "x.csv"))
    assert p.returncode == 1 and "does not exist" in p.stderr


@pytest.mark.parametrize(
    "content, args, code, words",
    [
        ("channels:\n  x: {keys: [[0, 0], [1, 1]\n", [], 1, "YAML syntax"),
        ("channels:\n  x: {keys: [[0, 0], [1, [1]]]}\n", [], 1, ":2:"),
        ("channels:\n  x: {keys: [[1, 0], [0, 1]]}\n", [], 1, "must increase"),
        ("channels:\n  x: {keys: [[0, 0], [1, .nan]]}\n", [], 1, "finite"),
        ("channels:\n  x: {interp: lineer, keys: [[0, 0]]}\n", [], 1, "did you mean 'linear'"),
        ("", [], 1, "empty clip"),
        (CLIP, ["--fps", "3", "--samples", "3"], 2, "give one"),
        (CLIP, ["--times", "1,2", "--start", "0"], 2, "--times"),
        (CLIP, ["--channels", "q"], 2, "no channel"),
        (CLIP, ["--rotations", "euler:ABC"], 2, "Euler order"),
        (CLIP, ["--end", "-1"], 2, "before --start"),
        (CLIP, ["--fps", "1e9"], 1, "--max-samples"),
    ],
)
def test_errors_are_one_line(tmp_path, content, args, code, words):
    p = tmp_path / "c.yaml"
    p.write_text(content)
    r = animcli_process("interpolate", str(p), *args)
    assert r.returncode == code
    assert r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("animcli: error: ")
    assert words in lines[0]
    assert "Traceback" not in r.stderr


def test_missing_file():
    r = animcli_process("interpolate", "no/such/clip.yaml")
    assert r.returncode == 1 and r.stderr.strip() == "animcli: error: no/such/clip.yaml: no such file"


def test_real_pipeline():
    reader = "import csv, sys; rows = list(csv.DictReader(sys.stdin)); print(len(rows), rows[-1]['t'])"
    shell = (f"cat {EXAMPLE} | {sys.executable} -c 'from animcli.cli import main; main()' interpolate - "
             f"| {sys.executable} -c \"{reader}\"")  # fmt: skip
    p = subprocess.run(shell, shell=True, capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["301", "10.0"]


def test_closed_pipe_is_quiet(tmp_path):
    # a long table (formatted by helper processes) into a pipe closed after two lines, a few
    # times: stopping while a helper writes a block once hung a multiprocessing pool's shutdown
    shell = f"{sys.executable} -c 'from animcli.cli import main; main()' interpolate {EXAMPLE} --fps 20000 | head -2"
    for _ in range(4):
        p = subprocess.run(["bash", "-o", "pipefail", "-c", shell], capture_output=True, text=True, timeout=60)
        assert p.returncode == 0 and p.stderr == ""
        assert len(p.stdout.splitlines()) == 2


def test_check(tmp_path):
    r = animcli_process("check", str(EXAMPLE))
    assert r.returncode == 0
    assert "theta2" in r.stdout and "overshoots" in r.stderr and "pchip does not" in r.stderr
    p = tmp_path / "lock.yaml"
    p.write_text(
        "channels:\n  r:\n    interp: slerp\n    keys:\n      - {t: 0, euler: [0, 0, 0]}\n"
        "      - {t: 1, euler: [0, 90, 0]}\n      - {t: 2, quat: [1, 0, 0, 0]}\n"
        "      - {t: 3, quat: [-1, 0, 0, 0]}\n"
    )
    r = animcli_process("check", str(p))
    assert r.returncode == 0 and "gimbal lock" in r.stderr and "opposite sign" in r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("channels: {}")
    assert animcli_process("check", str(bad)).returncode == 1


def test_convert():
    r = animcli_process("convert", "euler:ZYX", "quat", "90", "0", "0")
    np.testing.assert_allclose([float(x) for x in r.stdout.split()], [0.5**0.5, 0, 0, 0.5**0.5])
    r = animcli_process("convert", "matrix", "rotvec", "1", "0", "0", "0", "0", "-1", "0", "1", "0")
    np.testing.assert_allclose([float(x) for x in r.stdout.split()], [90, 0, 0])
    r = animcli_process("convert", "rpy", "axis-angle", input="0 0 90\n0,90,0\n")
    rows = [[float(x) for x in line.split()] for line in r.stdout.splitlines()]
    np.testing.assert_allclose(rows, [[0, 0, 1, 90], [0, 1, 0, 90]], atol=1e-12)
    r = animcli_process(
        "convert", "quat", "euler:ZYX", "--radians", "0.7071067811865476", "0", "0.7071067811865476", "0"
    )
    np.testing.assert_allclose([float(x) for x in r.stdout.split()], [0, np.pi / 2, 0], atol=1e-7)
    assert "gimbal lock" in r.stderr
    assert animcli_process("convert", "matrix", "quat", "1", "0", "0", "0", "1", "0", "0", "0", "-1").returncode == 1
    assert animcli_process("convert", "quat", "euler:XYZ", "1", "0", "0").returncode == 1
    assert animcli_process("convert", "quaternion", "matrix", "1", "0", "0", "0").returncode == 2


def test_help_and_version():
    for cmd in ([], ["interpolate"], ["check"], ["convert"]):
        r = animcli_process(*cmd, "--help")
        assert r.returncode == 0 and "animcli" in r.stdout
    assert "Examples" in animcli_process("interpolate", "--help").stdout
    assert animcli.__version__ in animcli_process("--version").stdout


def test_debug_shows_traceback(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("channels: {x: {keys: [[1, 0], [0, 1]]}}")
    r = animcli_process("interpolate", str(p), "--debug")
    assert r.returncode == 1 and "Traceback" in r.stderr


def test_interpolate_imports_only_what_it_needs(clip_file):
    """Start-up: plotting, video, the reducer's process pool and other formats' readers stay unloaded."""
    code = (
        "import sys; from animcli.cli.main import main\n"
        "try:\n    main(['interpolate', sys.argv[1], '--samples', '2'])\nexcept SystemExit:\n    pass\n"
        "heavy = {'matplotlib', 'imageio', 'multiprocessing', 'concurrent.futures', 'animcli.reduction.clip_reducer',\n"
        "         'animcli.formats.bvh', 'animcli.formats.gltf', 'animcli.curves.path', 'animcli.loader.path_node'}\n"
        "assert not heavy & set(sys.modules), sorted(heavy & set(sys.modules))\n"
    )
    p = subprocess.run([sys.executable, "-c", code, str(clip_file)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr


def test_shell_completion():
    env = {**os.environ, "COMP_WORDS": "animcli inter", "COMP_CWORD": "1", "_ANIMCLI_COMPLETE": "bash_complete"}
    cmd = [sys.executable, "-c", "from animcli.cli import main; main()"]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "interpolate" in p.stdout


def test_check_and_render_read_standard_input(tmp_path):
    text = EXAMPLE.read_text()
    p = animcli_process("check", "-", input=text)
    assert p.returncode == 0 and p.stdout.startswith("<stdin>: clip 'arm'")
    p = animcli_process("render", "-", "-o", str(tmp_path / "a.gif"), "--end", "0.2", "--size", "40x40", input=text)
    assert p.returncode == 0 and (tmp_path / "a.gif").stat().st_size > 0


def test_many_warnings_of_one_kind_are_counted_not_listed(tmp_path):
    """A channel whose every key flips sign: ten warnings, then one line counting the rest;
    --format json still lists every one, and --strict still fails."""
    keys = "".join(f"      - {{t: {i}, quat: [{(-1) ** i}, 0, 0, 0]}}\n" for i in range(40))
    p = tmp_path / "flips.yaml"
    p.write_text("channels:\n  r:\n    keys:\n" + keys + "  s:\n    keys:\n" + keys)
    r = animcli_process("check", str(p))
    lines = [line for line in r.stderr.splitlines() if "warning" in line]
    assert r.returncode == 0 and len(lines) == 2 * 11, r.stderr
    assert lines[10].endswith("channels.r: 29 more sign-flip warnings like these (animcli check --format json "
                              "lists them all)")  # fmt: skip
    assert "channels.s.keys[1]:" in lines[11] and "more sign-flip" in lines[21]
    r = animcli_process("check", str(p), "--format", "json")
    assert len(r.stdout.splitlines()) == 2 * 39
    assert animcli_process("check", str(p), "--strict").returncode == 1


def test_a_failed_write_stops_the_formatting_helpers_at_once():
    """A closed pipe while a long table is being formatted by helper processes: the helpers are
    stopped where the write fails (one may be blocked writing a block's text to this process),
    and none is left running."""
    from animcli.forked import can_fork
    from animcli.formats.delimited import write_csv

    if not can_fork():
        pytest.skip("no forked helpers on this platform")

    def children() -> list[int]:
        mine = []
        for pid in filter(str.isdigit, os.listdir("/proc")):
            try:
                with open(f"/proc/{pid}/stat") as fh:
                    if int(fh.read().rsplit(")", 1)[1].split()[1]) == os.getpid():
                        mine.append(int(pid))
            except (OSError, IndexError, ValueError):
                pass
        return mine

    class ClosedAfterOne(io.StringIO):
        def write(self, text: str) -> int:
            if self.tell() > 0:
                assert len(children()) >= 2  # the helpers are at work
                raise BrokenPipeError(32, "Broken pipe")
            return super().write(text)

    before = children()
    rows = 400_000
    blocks = (np.random.default_rng(i).normal(size=(8192, 5)) for i in range(0, rows, 8192))
    with pytest.raises(BrokenPipeError):
        write_csv(ClosedAfterOne(), ["t", "a", "b", "c", "d"], blocks, None, rows)
    assert children() == before


@pytest.mark.parametrize("how", ["dies formatting", "gone before a block is sent"])
def test_a_table_is_whole_when_a_formatting_helper_dies(monkeypatch, how):
    """A helper that dies (killed, out of memory) leaves its blocks and the rest to this process:
    the table is the same, row for row, as one formatted here alone."""
    from animcli import forked, number_text
    from animcli.formats.delimited import write_csv

    if not forked.can_fork():
        pytest.skip("no forked helpers on this platform")
    rng = np.random.default_rng(9)
    table = [rng.normal(size=(8192, 5)) for _ in range(12)]
    alone = io.StringIO()
    write_csv(alone, ["t", "a", "b", "c", "d"], iter(table), None, 0)  # too small to share: this process

    if how == "dies formatting":
        real = number_text._format_request

        def request(args):  # runs in the helper
            if args[0][0, 0] == table[5][0, 0]:
                os._exit(3)
            return real(args)

        monkeypatch.setattr(number_text, "_format_request", request)
    else:  # a stand-in whose fourth send finds its helper gone (a broken pipe)

        class Gone:
            def __init__(self) -> None:
                self.sent: dict[int, bytes] = {}
                self.sends = 0

            def send(self, i, request):
                self.sends += 1
                if self.sends == 4:
                    raise BrokenPipeError(32, "Broken pipe")
                self.sent[i] = number_text._format_request(request)

            def receive(self, i):
                return self.sent.pop(i)

            def close(self):
                pass

        monkeypatch.setattr(number_text, "_helpers", Gone)
    monkeypatch.setattr(number_text, "PARALLEL_CELLS", 1)  # shared, however short
    shared = io.StringIO()
    write_csv(shared, ["t", "a", "b", "c", "d"], iter(table), None, 8192 * 12)
    assert shared.getvalue() == alone.getvalue()
