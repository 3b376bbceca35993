"""Large clips (issue 12): long number lists and runs of key lines read as arrays, JSON clips read
by the json module. Each must give exactly what the per-node YAML reading gives: the same
samples, warnings and errors, every error at its own line and column."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import animcli
from animcli import loader
from animcli.checks import clip_warnings
from animcli.errors import ClipError
from animcli.loader import channels as channels_module
from animcli.loader import loads
from animcli.loader import nodes as N
from animcli.loader import numeric_runs as R

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


@pytest.fixture(autouse=True)
def arrays_for_small_clips(monkeypatch: pytest.MonkeyPatch) -> None:
    """Read clips of any size as arrays where they qualify (small ones are read node by node)."""
    monkeypatch.setattr(N, "MIN_TEXT", 0)


def slow_loads(text: str, source: str = "<clip>") -> animcli.Clip:
    """The reference: every number a YAML node (no arrays, no JSON parser)."""
    original_sub, original_json = R.substitute, loader._looks_like_json
    R.substitute = lambda text, compose_line: (text, {})  # type: ignore[assignment]
    loader._looks_like_json = lambda text: False  # type: ignore[assignment]
    try:
        return loads(text, source)
    finally:
        R.substitute, loader._looks_like_json = original_sub, original_json  # type: ignore[assignment]


def outcome(load, text: str, source: str = "c.yaml"):  # type: ignore[no-untyped-def]
    """What loading gives, in comparable form: the error line, or samples, angles and warnings."""
    try:
        clip = load(text, source)
    except ClipError as exc:
        return ("error", str(exc))
    out = {}
    for name, ch in clip.channels.items():
        t = np.linspace(ch.key_times[0] - 0.5, ch.key_times[-1] + 0.5, 301)
        t = np.concatenate((t, ch.key_times))
        out[name] = (ch.kind, ch.dim, ch.modes, ch.curve.sample(t).tobytes(),
                     None if ch.written_angles is None else ch.written_angles.tobytes())  # fmt: skip
    info = {k: (v.order, v.euler_keyed, v.shortest, v.written_index.tolist(), v.written_quats.tobytes())
            for k, v in clip.rotation_info.items()}  # fmt: skip
    warnings = [str(w) for w in clip_warnings(clip)]
    return ("clip", out, info, warnings, clip.start, clip.end)


def same(text: str, source: str = "c.yaml") -> tuple:  # type: ignore[type-arg]
    fast = outcome(loads, text, source)
    assert fast == outcome(slow_loads, text, source)
    return fast


# --- generated clips ---------------------------------------------------------------------------

NUMBER_TEXT = st.one_of(
    st.floats(-1e6, 1e6, allow_nan=False).map(repr),
    st.integers(-1000, 1000).map(str),
    st.sampled_from(["0", "-0", "+1", ".5", "-.5", "5.", "1e3", "1E-3", "2.5e+2", "007", "1_000", "0x1F", ".inf",
                     "1e999", "1.2.3", "abc", "'2'", "null", "1-2", "", "[]", "1 2", "e5", "-", "+.", "nan"]),
)  # fmt: skip


def _numbers(draw: st.DrawFn, count: int, bad: float) -> list[str]:
    """``count`` number texts, mostly plain, some ill-formed (with probability ``bad`` each)."""
    out = []
    for _ in range(count):
        if draw(st.floats(0, 1)) < bad:
            out.append(draw(NUMBER_TEXT))
        else:
            out.append(repr(draw(st.floats(-50, 50, allow_nan=False, width=32))))
    return out


def _times(draw: st.DrawFn, count: int) -> list[str]:
    steps = draw(st.lists(st.floats(0.001, 0.5), min_size=count, max_size=count))
    t = np.cumsum(steps).tolist()
    if draw(st.booleans()) and count > 2:
        i = draw(st.integers(1, count - 1))
        t[i] = t[i - 1] - draw(st.sampled_from([0.0, 0.1]))  # not increasing
    return [repr(float(x)) for x in t]


FORMS = {"quat": (4,), "xyzw": (4,), "rotvec": (3,), "euler": (3,), "rpy": (3,), "matrix": (3, 3), "axis": (3,)}


def _value(draw: st.DrawFn, form: str, bad: float) -> str:
    if form == "matrix":
        c, s = math.cos(draw(st.floats(-3, 3))), math.sin(draw(st.floats(-3, 3)))
        rows = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
        if draw(st.floats(0, 1)) < bad:
            rows[0][0] = draw(st.sampled_from([0.0, 1.0000004, 5.0, -1.0]))
        return "[" + ", ".join("[" + ", ".join(repr(x) for x in r) + "]" for r in rows) + "]"
    width = FORMS[form][0]
    nums = _numbers(draw, width, bad)
    if form == "quat" and draw(st.floats(0, 1)) < bad:
        nums = draw(st.sampled_from([["0", "0", "0", "0"], ["1.0000003", "0", "0", "0"], ["2", "0", "0", "0"]]))
    if draw(st.floats(0, 1)) < bad / 2:
        nums = nums[:-1]  # a wrong width
    return "[" + ", ".join(nums) + "]"


@st.composite
def clip_texts(draw: st.DrawFn) -> str:
    """A clip of one to three channels, each long enough to be read as arrays, written as key
    lines or columns, with ill-formed numbers and values now and then."""
    bad = draw(st.sampled_from([0.0, 0.0, 0.02, 0.1]))
    lines = ["channels:"]
    for c in range(draw(st.integers(1, 3))):
        count = draw(st.integers(R.MIN_ROWS, 40))
        times = _times(draw, count)
        kind = draw(st.sampled_from(["scalar", "vector", "rotation"]))
        layout = draw(st.sampled_from(["pairs", "mappings", "columns"]))
        lines.append(f"  c{c}:")
        if kind == "rotation":
            form = draw(st.sampled_from(sorted(FORMS)))
            mode = draw(st.sampled_from(["slerp", "squad", "spline", "euler", "nlerp"]))
            lines.append(f"    interp: {mode}")
            if draw(st.booleans()):
                lines.append("    shortest: false")
            values = [_value(draw, form, bad) for _ in range(count)]
            angles = _numbers(draw, count, bad) if form == "axis" else None
            order = draw(st.sampled_from([None, "ZYX", "xyz", "XYZ", "QQQ"])) if form == "euler" else None
            if layout == "pairs" and form == "quat":
                lines.append("    keys:")
                lines += [f"      - [{t}, {v}]" for t, v in zip(times, values, strict=True)]
                continue
            if layout in ("pairs", "mappings"):
                lines.append("    keys:")
                for i, (t, v) in enumerate(zip(times, values, strict=True)):
                    extra = f", angle: {angles[i]}" if angles else ""
                    extra += f", order: {order}" if order else ""
                    lines.append(f"      - {{t: {t}, {form}: {v}{extra}}}")
            else:
                lines.append("    keys:")
                lines.append(f"      t: [{', '.join(times)}]")
                lines.append(f"      {form}: [{', '.join(values)}]")
                if angles:
                    lines.append(f"      angle: [{', '.join(angles)}]")
                if order:
                    lines.append(f"      order: {order}")
            continue
        mode = draw(st.sampled_from(["linear", "catmull-rom", "natural", "step", "tcb", "cubic-bezier"]))
        lines.append(f"    interp: {mode}")
        if draw(st.booleans()):
            lines.append(f"    type: {draw(st.sampled_from(['scalar', 'vector']))}")
        width = draw(st.integers(2, 3))
        if kind == "vector":
            values = ["[" + ", ".join(_numbers(draw, width, bad)) + "]" for _ in range(count)]
        else:
            values = _numbers(draw, count, bad)
        if layout == "pairs":
            lines.append("    keys:")
            lines += [f"      - [{t}, {v}]" for t, v in zip(times, values, strict=True)]
        elif layout == "mappings":
            lines.append("    keys:")
            lines += [f"      - {{t: {t}, v: {v}}}" for t, v in zip(times, values, strict=True)]
        else:
            lines.append(f"    keys: {{t: [{', '.join(times)}], v: [{', '.join(values)}]}}")
    return "\n".join(lines) + "\n"


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(clip_texts())
def test_arrays_give_exactly_what_nodes_give(text: str) -> None:
    same(text)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(clip_texts())
def test_json_gives_exactly_what_yaml_gives(text: str) -> None:
    """The same clip as JSON (where it is one: every number parses) reads as the YAML does."""
    try:
        data = yaml.load(text, Loader=yaml.CSafeLoader)
        as_json = json.dumps(data, allow_nan=False)
    except (yaml.YAMLError, ValueError):
        return
    fast = outcome(loads, as_json, "c.json")
    reference = outcome(slow_loads, as_json, "c.json")
    assert fast == reference


def test_a_json_clip_finds_no_position_until_one_is_asked_for(monkeypatch: pytest.MonkeyPatch) -> None:
    """Finding a JSON node's line walks the text (re-decoding what comes before it), so a clean
    load must find none: done for every channel it made a 27 MB clip load in 7 s, not 2.5 s."""
    from animcli.loader import json_nodes

    walked: list[tuple[int, ...]] = []
    original = json_nodes.Locator._offset
    monkeypatch.setattr(json_nodes.Locator, "_offset", lambda self, path: walked.append(path) or original(self, path))
    channels = {f"c{i}": {"keys": {"t": list(range(20)), "v": [float(j) for j in range(20)]}} for i in range(5)}
    text = json.dumps({"channels": channels})
    clip = loads(text, "c.json")
    assert walked == []
    assert clip.marks["c3"] == (1, text.index('"c3": ') + len('"c3": ') + 1)  # asked for: found then
    assert len(walked) == 1


def test_the_examples_are_read_as_arrays_and_match_nodes() -> None:
    """A test that the fast paths are taken at all: with the per-key reader disabled, the
    examples written for it still load."""
    for path in (EXAMPLES / "sway.yaml", EXAMPLES / "sway.json"):
        text = path.read_text()
        reference = outcome(slow_loads, text, path.name)
        original = channels_module._scalar_channel, channels_module._rotation_channel

        def refuse(*args: object, **kwargs: object) -> None:
            raise AssertionError("the per-key reader was used")

        channels_module._scalar_channel = channels_module._rotation_channel = refuse  # type: ignore[assignment]
        try:
            assert outcome(loads, text, path.name) == reference
        finally:
            channels_module._scalar_channel, channels_module._rotation_channel = original
    assert outcome(loads, (EXAMPLES / "sway.json").read_text()) == outcome(loads, (EXAMPLES / "sway.yaml").read_text())


# --- placeholders out of place: the original text is read ------------------------------------

LONG = "[" + ", ".join(str(i) for i in range(40)) + "]"
KEY_LINES = "".join(f"      - [{i}, {i * 2}]\n" for i in range(20))


@pytest.mark.parametrize(
    "text",
    [
        f'name: "{LONG}"\nchannels:\n  x: {{keys: {{t: {LONG}, v: {LONG}}}}}\n',  # inside a quoted string
        f"name: |\n  {LONG}\nchannels:\n  x: {{keys: {{t: {LONG}, v: {LONG}}}}}\n",  # inside a block scalar
        f"# {LONG}\nchannels:\n  x: {{keys: {{t: {LONG}, v: {LONG}}}}}\n",  # in a comment
        f"channels:\n  x: {{keys: {{t: {LONG}, v: {LONG}}}}}\n  {LONG}: 1\n",  # a mapping key
        f"channels:\n  x: {{keys: {{t: {LONG}, v: {LONG}}}}}  # {LONG}\n",  # and a comment after
        f"channels:\n  x: {{keys: {{t: a{LONG}, v: {LONG}}}}}\n",  # glued to a word
        "description: |\n" + KEY_LINES.replace("      ", "  ") + "channels:\n  x:\n    keys:\n" + KEY_LINES,
        "channels:\n  x:\n    keys:\n" + KEY_LINES + "      - {t: 99, v: 1, interp: step}\n",  # mixed
        "channels:\n  x:\n    keys:\n" + KEY_LINES.replace("[10, 20]", "[10, 20]  # ten"),
        "channels:\n  x:\n    keys:\n" + KEY_LINES.replace("[10, 20]", "[10, 1e999]"),
        "channels:\n  x:\n    keys: &k\n" + KEY_LINES + "  y: {keys: *k}\n",  # an alias of a run
        "channels:\n  x:\n    keys:\n" + KEY_LINES.replace("[5, 10]", "[5, 10, 2]"),
        f"channels:\n  x: {{keys: {{t: {LONG[:-1]}, 1 2], v: {LONG}}}}}\n",
        f"channels:\n  x: {{keys: {{t: {LONG}, v: {LONG}}}}}\n" + f"  y: {{keys: {{t: {LONG}, v: {LONG}}}}}\n" * 2,
        "channels: {x: {keys: {t: " + LONG + ", v: " + LONG.replace("7,", "7.0.0,") + "}}}\n",
    ],
)
def test_where_a_list_is_not_a_plain_list_the_text_is_read_as_written(text: str) -> None:
    same(text)


def test_every_line_and_column_after_a_list_stays_where_it_was() -> None:
    text = f"channels:\n  x: {{keys: {{t: {LONG}, v: {LONG}}}, interp: linar}}\n"
    message = same(text)[1]
    column = text.splitlines()[1].index("linar") + 1
    assert message.startswith(f"c.yaml:2:{column}:")
    wrapped = "channels:\n  x:\n    keys:\n      t: [" + ",\n          ".join(map(str, range(40))) + "]\n"
    wrapped += "      v: [" + ", ".join(map(str, range(40))) + "]\n    interp: linar\n"
    assert same(wrapped)[1].startswith("c.yaml:45:13:")


# --- errors at their own place -----------------------------------------------------------------


def _error(text: str, source: str = "c.yaml") -> str:
    kind, message = same(text, source)[:2]
    assert kind == "error"
    return message


def _at(text: str, needle: str, occurrence: int = 1) -> tuple[int, int]:
    offset = -1
    for _ in range(occurrence):
        offset = text.index(needle, offset + 1)
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


def test_a_bad_number_in_a_long_list_is_reported_at_its_own_line_and_column() -> None:
    times = ", ".join(str(i) for i in range(30))
    text = f"channels:\n  x:\n    keys:\n      t: [{times}]\n      v: [{times.replace('17', '1.7.1')}]\n"
    line, col = _at(text, "1.7.1")
    assert _error(text).startswith(f"c.yaml:{line}:{col}: channels.x.keys[17].v: expected a number")


def test_a_time_out_of_order_is_reported_at_that_time() -> None:
    times = ", ".join(str(i) for i in range(30)).replace(", 20,", ", 18.5,")
    text = f"channels:\n  x: {{keys: {{t: [{times}], v: [{times}]}}}}\n"
    line, col = _at(text, "18.5")
    assert _error(text).startswith(f"c.yaml:{line}:{col}: channels.x.keys[20].t: key times must increase")
    rows = "".join(f"    - [{t}, 1]\n" for t in [*range(20), 5])
    line, col = _at("channels:\n  x:\n    keys:\n" + rows, "[5, 1]", 2)
    message = _error("channels:\n  x:\n    keys:\n" + rows)
    assert message.startswith(f"c.yaml:{line}:{col + 1}: channels.x.keys[20][0]: key times must increase")


def test_lists_of_unequal_length_and_wrong_widths_point_at_the_list() -> None:
    times = ", ".join(str(i) for i in range(30))
    text = f"channels:\n  x:\n    keys:\n      t: [{times}]\n      v: [{times}, 30]\n"
    assert _error(text).startswith("c.yaml:5:10: channels.x.keys.v: 'v' has 31 entries and 't' has 30")
    euler = ", ".join("[1, 2, 3]" for _ in range(29)) + ", [1, 2]"
    text = f"channels:\n  r:\n    keys:\n      t: [{times}]\n      euler: [{euler}]\n"
    line, col = _at(text, "[1, 2]")
    assert _error(text).startswith(f"c.yaml:{line}:{col}: channels.r.keys[29].euler: expected 3 numbers")


def test_a_refused_orientation_and_a_renormalised_one_are_at_their_key() -> None:
    rows = [f"      - {{t: {i}, quat: [1, 0, 0, 0]}}\n" for i in range(20)]
    rows[12] = "      - {t: 12, quat: [0, 0, 0, 0]}\n"
    text = "channels:\n  r:\n    keys:\n" + "".join(rows)
    line, col = _at(text, "[0, 0, 0, 0]")
    assert _error(text).startswith(f"c.yaml:{line}:{col}: channels.r.keys[12].quat: a zero quaternion")
    rows[12] = "      - {t: 12, quat: [2, 0, 0, 0]}\n"
    text = "channels:\n  r:\n    keys:\n" + "".join(rows)
    warnings = same(text)[3]
    line, col = _at(text, "[2, 0, 0, 0]")
    assert warnings[0].startswith(f"c.yaml:{line}:{col}: channels.r.keys[12].quat: quaternion of length 2")


def test_json_lists_are_parsed_before_the_json_module_sees_them(monkeypatch: pytest.MonkeyPatch) -> None:
    """Long lists of numbers in a JSON clip reach json.loads as placeholders (a Python float per
    number was most of the load), on one line or many, and give what the json module gives."""
    from animcli.loader import json_nodes

    seen: list[str] = []
    original = json.loads
    monkeypatch.setattr(json_nodes.json, "loads", lambda text, **kw: seen.append(text) or original(text, **kw))
    times = [i / 30 for i in range(60)]
    data = {
        "channels": {
            "x": {"keys": {"t": times, "v": [t * t for t in times]}},
            "r": {"type": "rotation", "keys": {"t": times, "euler": [[t, -t, 0.5] for t in times]}},
        }
    }
    for indent in (None, 2):
        seen.clear()
        text = json.dumps(data, indent=indent)
        clip = loads(text, "c.json")
        assert len(seen) == 1 and "0.03333" not in seen[0]
        assert same(text, "c.json") == same(yaml.safe_dump(data), "c.yaml")  # and the per-node reading
        np.testing.assert_array_equal(clip.channels["x"].curve.values[:, 0], [t * t for t in times])


def test_a_json_list_inside_a_string_is_left_to_the_json_module() -> None:
    listed = "[" + ", ".join(str(i) for i in range(30)) + "]"
    data = {"name": f"take {listed}", "channels": {"x": {"keys": {"t": list(range(30)), "v": list(range(30))}}}}
    clip = loads(json.dumps(data), "c.json")
    assert clip.name == f"take {listed}"
    data["channels"]["x"]["keys"]["v"] = [*range(17), True, *range(18, 30)]  # not a number: at its place
    text = json.dumps(data, indent=1)
    line = text[: text.index("true")].count("\n") + 1
    assert _error(text, "c.json").startswith(f"c.json:{line}:")


def test_a_json_like_clip_with_numbers_json_refuses_reads_as_yaml_reads_it() -> None:
    """A list holding +1 or .5 (YAML numbers, not JSON ones) makes the text no JSON; read with its
    lists as arrays it still gives YAML's reading, errors at the same places (the positions are
    found in the text with its lists replaced, which is JSON)."""
    times = ", ".join(f"{i / 10}" for i in range(30))
    later = ", ".join(f"{i / 10}" for i in [*range(20), 3, *range(21, 30)])
    text = (
        f'{{"channels": {{\n "a": {{"keys": {{"t": [+0, {times[5:]}], "v": [{times}]}}}},\n'
        f' "b": {{"keys": {{"t": [{later}], "v": [.5, {times[5:]}]}}}}}}}}\n'
    )
    message = _error(text, "c.json")
    line, col = _at(text, "0.3, 2.1")
    assert message.startswith(f"c.json:{line}:{col}: channels.b.keys[20].t: key times must increase"), message


def test_json_errors_are_at_their_line_and_column() -> None:
    times = list(range(30))
    data = {"channels": {"x": {"keys": {"t": times, "v": times}, "interp": "linar"}}}
    text = json.dumps(data, indent=2)
    line, col = _at(text, '"linar"')
    assert _error(text, "c.json").startswith(f"c.json:{line}:{col}: channels.x.interp: unknown interpolation mode")
    data["channels"]["x"]["interp"] = "linear"
    data["channels"]["x"]["keys"]["t"] = [*times[:20], 3.25, *times[21:]]
    text = json.dumps(data, indent=2)
    line, col = _at(text, "3.25")
    assert _error(text, "c.json").startswith(f"c.json:{line}:{col}: channels.x.keys[20].t: key times must increase")
    text = text.replace('"interp"', '"keys"')
    line, col = _at(text, '"keys"', 2)
    assert _error(text, "c.json").startswith(f"c.json:{line}:{col}: channels.x.keys: duplicate key 'keys'")


def test_text_that_is_not_json_is_read_as_yaml() -> None:
    text = "{channels: {x: {keys: [[0, 1], [1, 2]]}}}"
    assert same(text)[0] == "clip"
    assert _error('{"channels": {"x": {"keys": [[0, 1], [1, 2]],}}').startswith("c.yaml:2:1: YAML syntax")


ODD_NUMBERS = ["1e5", "-0", "+.5", "5.", "0.1e-3", "123456789012345678901234567890"]


@given(st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=1, max_size=50),
       st.lists(st.sampled_from(ODD_NUMBERS), max_size=5))  # fmt: skip
def test_numbers_parse_as_float_parses_them(values: list[float], odd: list[str]) -> None:
    texts = [repr(v) for v in values] + odd
    parsed = R._numbers(" ".join(texts).encode(), len(texts))
    assert parsed is not None
    assert [float(x) for x in texts] == parsed.tolist()


def test_a_run_and_a_list_are_one_array_each() -> None:
    text = "channels:\n  x:\n    keys:\n" + KEY_LINES + f"  y: {{keys: {{t: {LONG}, v: {LONG}}}}}\n"
    root = N.compose(text, N.Ctx("c"))
    x_keys = root.value[0][1].value[0][1].value[0][1]
    assert type(x_keys) is R.SplicedSequenceNode and type(x_keys.parts[0]) is R.RowsNode
    assert x_keys.parts[0].array.shape == (20, 2)
    assert len(x_keys.value) == 20 and x_keys.value[3].value[1].value == "6"  # the nodes, when asked
    assert x_keys.value[3].value[1].start_mark.line == 6


@st.composite
def mutated_examples(draw: st.DrawFn) -> str:
    """The examples written for the array readers, with numbers, lines and characters broken."""
    text = draw(st.sampled_from([(EXAMPLES / n).read_text() for n in ("sway.yaml", "sway.json", "pendulum.yaml")]))
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["number", "line", "char"]))
        if op == "number":
            spans = [m.span() for m in R._NUMBER.finditer(text)]
            a, b = draw(st.sampled_from(spans))
            text = text[:a] + draw(NUMBER_TEXT) + text[b:]
        elif op == "line":
            lines = text.split("\n")
            i, j = draw(st.integers(0, len(lines) - 1)), draw(st.integers(0, len(lines) - 1))
            lines[i] = lines[j] if draw(st.booleans()) else ""
            text = "\n".join(lines)
        else:
            i = draw(st.integers(0, len(text) - 1))
            text = text[:i] + draw(st.sampled_from(["[", "]", ",", " ", "#", "{", "'", ""])) + text[i + 1 :]
    return text


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated_examples())
def test_broken_examples_read_as_the_nodes_read_them(text: str) -> None:
    same(text, "c.json" if text.lstrip().startswith("{") else "c.yaml")


@st.composite
def _list_texts(draw: st.DrawFn) -> str:
    """A flow list of numbers of depth 1 to 3, then up to three one-character edits: what the
    array reader must either read exactly as YAML does or leave to YAML."""
    shape = draw(st.lists(st.integers(1, 3), min_size=1, max_size=3))
    numbers = iter(draw(st.lists(st.sampled_from(["0", "1.5", "-2", "3e1", ".5", "+4"]), min_size=27, max_size=27)))

    def nested(level: int) -> str:
        inner = [nested(level + 1) if level + 1 < len(shape) else next(numbers) for _ in range(shape[level])]
        return "[" + draw(st.sampled_from([",", ", ", " ,"])).join(inner) + "]"

    text = nested(0)
    for _ in range(draw(st.integers(0, 3))):
        at = draw(st.integers(0, len(text)))
        edit = draw(st.sampled_from(["", ",", "[", "]", " ", "1", "-", "."]))
        text = text[:at] + edit + text[at + (1 if draw(st.booleans()) else 0) :]
    return text


@settings(max_examples=500, deadline=None)
@given(_list_texts())
@example("[[1, 2], [3 4,]]")  # two numbers in one item, and an empty one: the counts still agree
@example("[[1, 2], [,3 4]]")
@example("[1, 2, 3 4, ]")
@example("[[1, 2]3, [4]]")
@example("[[1, 2], 3[4]]")
def test_a_list_read_as_an_array_is_what_yaml_reads(text: str) -> None:
    if not text.startswith("[") or R._groups(text, 0, len(text)) != [(0, len(text))]:
        return  # the reader only ever gets one whole bracketed group
    array = R._block_array(text.encode("ascii"))
    if array is None:
        return
    assert np.array_equal(array, np.asarray(yaml.safe_load(text), dtype=np.float64))
