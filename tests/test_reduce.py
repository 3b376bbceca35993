"""``animcli reduce`` (issue 15): the bound holds on the reference grid and the check grid between
it, measured here independently (SciPy's rotations, numpy's interp); linear keys are the optimum
among keys at the samples (a brute-force dynamic programme is the oracle) and never more than
Douglas–Peucker's; cubic keys need far fewer on smooth motion."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from animcli.cli.main import cli
from animcli.clip import Clip
from animcli.curves.rotation import RotationChannel
from animcli.curves.scalar import ScalarChannel
from animcli.formats import read_clip
from animcli.formats.gltf_export import reduce_keys
from animcli.formats.yaml_clip import dump
from animcli.loader import loads
from animcli.reduction import fewest_keys as fk
from animcli.reduction import reduce_clip
from animcli.reduction.clip_reducer import check_grid, frame_times
from animcli.reduction.cubic_fit import fit_cubic_keys
from animcli.reduction.fewest_keys import SAFETY, fewest_linear_keys, fewest_slerp_keys

ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT / "tests" / "data" / "corpus"
BVH_FILES = sorted((CORPUS / "bvh").glob("*.bvh"))
GLTF_FILES = sorted(p for p in (CORPUS / "gltf").rglob("*") if p.suffix in (".gltf", ".glb"))
SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Geodesic angle (radians) between quaternion rows w, x, y, z, by SciPy."""
    ra, rb = Rotation.from_quat(a[:, [1, 2, 3, 0]]), Rotation.from_quat(b[:, [1, 2, 3, 0]])
    return (ra.inv() * rb).magnitude()  # type: ignore[no-any-return]


def _brute_fewest(t: np.ndarray, v: np.ndarray, bound: float, rotation: bool) -> int:
    """The fewest keys at the samples, by trying every pair (the oracle of the optimum)."""
    n = len(t)

    def holds(a: int, b: int) -> bool:
        if b - a < 2:
            return True
        inner = np.arange(a + 1, b)
        if rotation:
            slerp = Slerp([t[a], t[b]], Rotation.from_quat(v[[a, b]][:, [1, 2, 3, 0]]))
            got = slerp(t[inner]).as_quat()[:, [3, 0, 1, 2]]
            return bool(np.all(_angle(got, v[inner]) <= bound))
        line = np.stack([np.interp(t[inner], t[[a, b]], v[[a, b], j]) for j in range(v.shape[1])], axis=1)
        return bool(np.all(np.abs(line - v[inner]) <= bound))

    best = [0] + [n + 1] * (n - 1)
    for b in range(1, n):
        best[b] = min(best[a] + 1 for a in range(b) if holds(a, b))
    return best[-1] + 1


def _walk(rng: np.random.Generator, n: int, step: float) -> np.ndarray:
    """A random rotation walk ``(n, 4)``, sign-continuous."""
    q = [np.array([1.0, 0, 0, 0])]
    for _ in range(n - 1):
        d = Rotation.from_rotvec(rng.normal(size=3) * step).as_quat()[[3, 0, 1, 2]]
        r = Rotation.from_quat(q[-1][[1, 2, 3, 0]]) * Rotation.from_quat(d[[1, 2, 3, 0]])
        nq = r.as_quat()[[3, 0, 1, 2]]
        q.append(nq if nq @ q[-1] >= 0 else -nq)
    return np.array(q)


# -- the optimum among keys at the samples ----------------------------------------------------


@SETTINGS
@given(seed=st.integers(0, 10_000), n=st.integers(3, 36), dim=st.integers(1, 3), bound=st.floats(0.05, 1.0))
def test_linear_keys_are_the_fewest_at_the_samples(seed: int, n: int, dim: int, bound: float) -> None:
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.1, 1.0, n))
    v = np.cumsum(rng.normal(size=(n, dim)), axis=0)
    keys = fewest_linear_keys(t, v, bound)
    assert keys[0] == 0 and keys[-1] == n - 1 and np.all(np.diff(keys) > 0)
    assert len(keys) == _brute_fewest(t, v, bound * SAFETY, rotation=False)
    line = np.stack([np.interp(t, t[keys], v[keys, j]) for j in range(dim)], axis=1)
    assert np.max(np.abs(line - v)) <= bound
    assert len(keys) <= len(reduce_keys(t, v, bound, rotation=False))  # Douglas–Peucker-style split


@SETTINGS
@given(seed=st.integers(0, 10_000), n=st.integers(3, 30), step=st.floats(0.01, 0.3), bound_deg=st.floats(0.5, 5))
def test_slerp_keys_are_the_fewest_at_the_samples(seed: int, n: int, step: float, bound_deg: float) -> None:
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.1, 1.0, n))
    q = _walk(rng, n, step)
    bound = np.deg2rad(bound_deg)
    keys = fewest_slerp_keys(t, q, bound)
    assert len(keys) == _brute_fewest(t, q, bound * SAFETY, rotation=True)
    slerp = Slerp(t[keys], Rotation.from_quat(q[keys][:, [1, 2, 3, 0]]))
    assert np.max(_angle(slerp(t).as_quat()[:, [3, 0, 1, 2]], q)) <= bound
    assert len(keys) <= len(reduce_keys(t, q, bound, rotation=True))


def test_holes_in_the_edge_set_are_searched_exactly() -> None:
    # a sample that a long line passes but a shorter one from the same key misses: the edge
    # (0, 3) holds while (0, 2) does not, so the graph is not an interval per key
    t = np.arange(5.0)
    v = np.array([0.0, 1.0, 0.4, 3.0, 3.0])
    keys = fewest_linear_keys(t, v, 0.35)
    assert len(keys) == _brute_fewest(t, v[:, None], 0.35 * SAFETY, rotation=False)


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 100_000), n=st.integers(2, 60), hole=st.floats(0.0, 0.8))
def test_the_path_search_is_a_shortest_path_on_any_forward_graph(seed: int, n: int, hole: float) -> None:
    # edges (a, a + 1) always, longer ones at random with holes: the interval relaxation, its
    # walk back, the backtracking and the exact search must still find a shortest real path
    rng = np.random.default_rng(seed)
    edges = {(a, a + 1) for a in range(n - 1)}
    for a in range(n - 1):
        for b in range(a + 2, min(n, a + 8)):
            if rng.random() > hole:
                edges.add((a, b))
    reach = np.array([max([b for (x, b) in edges if x == a], default=a) for a in range(n)], dtype=np.intp)

    def holds(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.array([(int(i), int(j)) in edges for i, j in zip(a, b, strict=True)], dtype=bool)

    best = [0] + [n + 1] * (n - 1)
    for b in range(1, n):
        best[b] = min(best[a] + 1 for a in range(b) if (a, b) in edges)
    path = fk._fewest(reach, holds)
    assert path[0] == 0 and path[-1] == n - 1
    assert all((int(a), int(b)) in edges for a, b in itertools.pairwise(path))
    assert len(path) == best[-1] + 1


def test_the_optimum_saves_keys_over_douglas_peucker_on_real_mocap() -> None:
    take = read_clip(str(CORPUS / "bvh" / "bvhpython_test_mocapbank.bvh"))
    ours = theirs = 0
    for ch in take.channels.values():
        if ch.kind == "rotation":
            q = ch.curve.sample(ch.key_times)
            ours += len(fewest_slerp_keys(ch.key_times, q, np.deg2rad(0.1)))
            theirs += len(reduce_keys(ch.key_times, q, np.deg2rad(0.1), rotation=True))
    assert ours < 0.97 * theirs  # measured: 4054 against 4292 (30 fps mocap needs keys on most frames at 0.1 degrees)


# -- cubic keys ------------------------------------------------------------------------------


def test_cubic_keys_on_smooth_motion_need_at_most_half_the_linear_keys() -> None:
    t = np.arange(1201) / 120
    v = np.stack([30 * np.sin(1.3 * t), 10 * np.cos(0.7 * t + 1)], axis=1)
    lin = fewest_linear_keys(t, v, 1e-3)
    cub = fit_cubic_keys(t, v, 1e-3, np.ones(len(t), dtype=bool), rotation=False)
    assert len(cub.keys) * 2 <= len(lin)
    slopes = [{"in": cub.slope_in[i], "out": cub.slope_out[i]} for i in range(len(cub.keys))]
    hermite = ScalarChannel(t[cub.keys], v[cub.keys], "hermite", options=slopes)
    assert np.max(np.abs(hermite.sample(t) - v)) <= 1e-3


def test_cubic_rotation_keys_hold_the_angle() -> None:
    rng = np.random.default_rng(8)
    t = np.arange(600) / 60
    q = _walk(rng, 600, 0.01)
    cub = fit_cubic_keys(t, q, np.deg2rad(0.1), np.ones(len(t), dtype=bool), rotation=True)
    slopes = [{"in": cub.slope_in[i], "out": cub.slope_out[i]} for i in range(len(cub.keys))]
    ch = RotationChannel(t[cub.keys], q[cub.keys], "hermite", options=slopes)
    assert np.rad2deg(np.max(_angle(ch.sample(t), q))) <= 0.1
    assert len(cub.keys) < len(fewest_slerp_keys(t, q, np.deg2rad(0.1)))


# -- whole clips: the bound on the reference and check grids ---------------------------------


def _assert_bound(before: Clip, after: Clip, max_error: float, max_angle: float, fps: float | None = None) -> None:
    """Every channel of ``after`` within the bound of ``before`` on the frames (at ``fps``) and
    every key time, and at three points between each neighbouring pair of them."""
    frames = frame_times(before.start, before.end, fps or before.fps)
    for name, ch in before.channels.items():
        grid, _ = check_grid(np.unique(np.concatenate([frames, ch.key_times])))
        a, b = ch.curve.sample(grid), after.channels[name].curve.sample(grid)
        if ch.kind == "rotation":
            assert np.rad2deg(_angle(a, b)).max() <= max_angle * (1 + 1e-9), name
        else:
            assert np.abs(a - b).max() <= max_error * (1 + 1e-9), name


def _clip(curves: dict, fps: float = 30.0, **kw: object) -> Clip:
    return Clip.from_channels(curves, fps=fps, **kw)  # type: ignore[arg-type]


@SETTINGS
@given(seed=st.integers(0, 10_000), kind=st.sampled_from(["smooth", "noisy", "steps", "flat"]),
       interp=st.sampled_from(["auto", "linear", "hermite"]))  # fmt: skip
def test_the_bound_holds_on_every_kind_of_signal(seed: int, kind: str, interp: str) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(20, 200))
    t = np.arange(n) / 30
    if kind == "smooth":
        v = 20 * np.sin(rng.uniform(0.5, 3) * t + rng.uniform(0, 6))
    elif kind == "noisy":
        v = np.cumsum(rng.normal(size=n)) + rng.normal(scale=0.01, size=n)
    elif kind == "steps":
        v = np.repeat(rng.normal(size=n // 10 + 1) * 5, 10)[:n]
    else:
        v = 3 + rng.normal(scale=1e-4, size=n)
    q = _walk(rng, n, 0.05 if kind != "flat" else 1e-6)
    source = _clip({"x": ScalarChannel(t, v), "r": RotationChannel(t, q)})
    reduced, reports = reduce_clip(source, 1e-3, 0.1, interp)
    _assert_bound(source, reduced, 1e-3, 0.1)
    assert {r.name for r in reports} == {"x", "r"}
    if kind == "flat":
        assert all(len(ch.key_times) == 1 for ch in reduced.channels.values())


def test_sparse_channels_are_resampled_and_reduced_from_their_curves() -> None:
    t = np.array([0.0, 1.0, 2.5, 4.0])
    turns = Rotation.from_euler("z", [[0], [90], [200], [10]], degrees=True).as_quat()[:, [3, 0, 1, 2]]
    handles = [{"out": [0.3, 2.0]}, {"in": [-0.3, 0.0]}, {}, {}]
    curves = {
        "ease": ScalarChannel(t, [0.0, 10.0, -3.0, 2.0], "sine-in-out"),
        "handles": ScalarChannel(t, [0.0, 1.0, 0.5, 2.0], "bezier", options=handles),
        "turn": RotationChannel(t, turns, "squad"),
    }
    source = _clip(curves, fps=24)
    for interp in ("linear", "hermite"):
        reduced, _ = reduce_clip(source, 1e-3, 0.1, interp)
        _assert_bound(source, reduced, 1e-3, 0.1)
        modes = {m for ch in reduced.channels.values() for m in ch.modes}
        assert modes <= {"linear", "slerp", "hermite"}


def test_steps_stay_steps_and_a_one_frame_ramp_stays_sharp() -> None:
    t = np.arange(61) / 30
    ramp = np.where(t < 1.0, 0.0, 10.0)  # linear keys on every frame: a ramp over one frame
    held = ScalarChannel([0.0, 0.5, 1.5], [1.0, 4.0, -2.0], "step")
    source = _clip({"ramp": ScalarChannel(t, ramp), "held": held})
    reduced, _ = reduce_clip(source)
    _assert_bound(source, reduced, 1e-3, 0.1)
    r = reduced.channels["ramp"]
    assert 29 / 30 in r.key_times.round(12) or np.any(np.isclose(r.key_times, 29 / 30))
    assert np.any(np.isclose(r.key_times, 1.0))
    x = np.linspace(0, 2, 2001)
    assert np.array_equal(reduced.channels["held"].curve.sample(x), held.sample(x))
    assert reduced.channels["held"].modes[:-1] == ("step", "step")


def test_step_runs_and_smooth_runs_join_at_their_shared_keys() -> None:
    t = np.arange(0, 91) / 30
    modes = ["linear"] * 30 + ["step"] * 30 + ["linear"] * 31
    v = np.where(t < 1, np.sin(3 * t), np.where(t < 2, np.round(t * 4), np.cos(2 * t) * 4))
    for interp in ("linear", "hermite"):
        source = _clip({"x": ScalarChannel(t, v, modes)})
        reduced, _ = reduce_clip(source, 1e-3, interp=interp)
        _assert_bound(source, reduced, 1e-3, 0.1)
        got = reduced.channels["x"]
        assert "step" in got.modes and interp in got.modes
        assert len(got.key_times) < len(t)


def test_cycling_channels_keep_their_key_span_and_hold_over_the_whole_range() -> None:
    t = np.arange(31) / 30
    v = np.sin(2 * np.pi * t) * 5
    source = _clip({"c": ScalarChannel(t, v, extrapolate="cycle"), "p": ScalarChannel(t, v, extrapolate="pingpong"),
                    "l": ScalarChannel(t, v, extrapolate="linear")}, fps=40, start=-0.7, end=3.3)  # fmt: skip
    reduced, _ = reduce_clip(source)
    _assert_bound(source, reduced, 1e-3, 0.1)
    assert reduced.channels["c"].key_times[0] == 0 and reduced.channels["c"].key_times[-1] == 1


def test_fps_sets_the_reference_grid() -> None:
    t = np.linspace(0, 2, 5)
    source = _clip({"x": ScalarChannel(t, [0, 3, -1, 4, 0], "catmull-rom")}, fps=10)
    reduced, _ = reduce_clip(source, fps=120)
    _assert_bound(source, reduced, 1e-3, 0.1, fps=120)


@pytest.mark.parametrize("path", BVH_FILES + GLTF_FILES, ids=lambda p: p.name)
def test_corpus_files_reduce_within_the_bound(path: Path) -> None:
    source = read_clip(str(path))
    reduced, reports = reduce_clip(source, 1e-3)
    _assert_bound(source, reduced, 1e-3, 0.1)
    assert sum(r.after for r in reports) <= sum(r.before for r in reports) + len(reports)
    back = loads(dump(reduced), "<reduced>")  # the written clip loads back to the same curves
    x = np.linspace(source.start, source.end, 301)
    for name, ch in reduced.channels.items():
        # (a float32 file's kept keys are written as their float32 text: within a float32 step)
        np.testing.assert_allclose(back.channels[name].curve.sample(x), ch.curve.sample(x), atol=1e-5)


def test_bvh_takes_get_far_fewer_keys() -> None:
    source = read_clip(str(CORPUS / "bvh" / "bvhpython_test_mocapbank.bvh"))
    _, reports = reduce_clip(source)
    rotations = [r for r in reports if r.rotation]
    assert sum(r.after for r in rotations) < 0.5 * sum(r.before for r in rotations)
    hips = next(r for r in reports if r.name == "Hips_translation")
    assert hips.after < 0.3 * hips.before  # the take is in centimetres: the default bound is 1e-4 of 170 cm


@pytest.mark.parametrize("path", sorted((CORPUS / "bvh").glob("*.bvh")), ids=lambda p: p.name)
def test_a_reduced_take_is_a_smaller_file_than_its_import(path: Path) -> None:
    """import | reduce turned a 354 KB import into a 530 KB "reduced" file (issue 26): Euler keys became
    quaternions with 4-D tangents, and the absolute 1e-3 bound was nothing in centimetres. Euler-keyed
    takes reduce to Euler keys (slerp), auto keeps whichever writes fewer numbers, the bound is relative."""
    source = read_clip(str(path))
    imported = dump(source)
    reduced, reports = reduce_clip(source)
    written = dump(reduced)
    frames = len(source.channels[next(iter(source.channels))].key_times)
    assert len(written) < len(imported) if frames > 2 else len(written) <= len(imported)  # 2 frames: nothing to drop
    back = loads(written, "<reduced>")
    for name, ch in back.channels.items():
        if ch.kind == "rotation" and "hermite" not in ch.modes:
            assert ch.written_angles is not None, name  # written as Euler angles, in the take's order
    assert all(r.error <= r.bound for r in reports)


# -- the command -----------------------------------------------------------------------------


def test_reduce_command_writes_a_clip_and_reports_each_channel(tmp_path: Path) -> None:
    bvh = CORPUS / "bvh" / "bvhpython_test_freebvh.bvh"
    imported = CliRunner().invoke(cli, ["import", str(bvh)])
    assert imported.exit_code == 0
    out = tmp_path / "take.yaml"
    result = CliRunner().invoke(cli, ["reduce", "-", "-o", str(out)], input=imported.stdout)
    assert result.exit_code == 0, result.output
    assert result.stdout == ""
    lines = [line for line in result.stderr.splitlines() if " keys " in line]
    source = read_clip(str(bvh))
    assert len(lines) == len(source.channels)
    assert all(" → " in line and "max error" in line and " at t=" in line for line in lines)
    reduced = read_clip(str(out))
    assert reduced.skeleton is not None and len(reduced.skeleton.joints) == len(source.skeleton.joints)  # type: ignore[union-attr]
    _assert_bound(source, reduced, 1e-3, 0.1)


def test_reduce_command_options(tmp_path: Path) -> None:
    example = ROOT / "examples" / "robot.yaml"
    out = tmp_path / "robot.yaml"
    result = CliRunner().invoke(cli, ["reduce", str(example), "--channels", "elbow", "--interp", "linear",
                                      "--max-error", "0.01", "--fps", "60", "-o", str(out)])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert [line.split(":")[1].strip() for line in result.stderr.splitlines() if " keys " in line] == ["elbow"]
    before, after = read_clip(str(example)), read_clip(str(out))
    assert after.channels["elbow"].modes[0] == "linear"
    for name in before.channels:  # the others are kept as they were
        if name != "elbow":
            x = np.linspace(0, 6, 101)
            np.testing.assert_allclose(after.channels[name].curve.sample(x), before.channels[name].curve.sample(x),
                                       atol=1e-12)  # fmt: skip
    assert after.render == before.render and after.skeleton is not None
    _assert_bound(before, after, 0.01, 0.1, fps=60)


@pytest.mark.parametrize("args, text", [
    (["--channels", "nope"], "no channel 'nope'"),
    (["--interp", "squad"], "Invalid value for '--interp'"),
    (["--max-error", "0"], "Invalid value for '--max-error'"),
])  # fmt: skip
def test_reduce_command_refuses_bad_options(args: list[str], text: str) -> None:
    result = CliRunner().invoke(cli, ["reduce", str(ROOT / "examples" / "robot.yaml"), *args])
    assert result.exit_code == 2
    assert text in result.stderr


def test_reduced_hermite_keys_export_exactly_to_gltf(tmp_path: Path) -> None:
    out = tmp_path / "take.yaml"
    bvh = CORPUS / "bvh" / "bvhio_example.bvh"
    assert CliRunner().invoke(cli, ["reduce", str(bvh), "--interp", "hermite", "-o", str(out)]).exit_code == 0
    result = CliRunner().invoke(cli, ["export", str(out), "-o", str(tmp_path / "take.glb")])
    assert result.exit_code == 0, result.output
    reports = [line for line in result.stderr.splitlines() if "keys" in line and "wrote" not in line]
    assert reports and all("exact" in line for line in reports), reports
    cubic = [line for line in reports if "CUBICSPLINE" in line]
    assert cubic


def test_the_written_yaml_uses_the_columnar_key_form(tmp_path: Path) -> None:
    t = np.arange(100) / 30
    source = _clip({"x": ScalarChannel(t, np.sin(t))})
    reduced, _ = reduce_clip(source, interp="hermite")
    doc = yaml.safe_load(dump(reduced))
    keys = doc["channels"]["x"]["keys"]
    assert set(keys) >= {"t", "v", "in", "out"} and len(keys["t"]) == len(keys["v"])


@pytest.mark.parametrize("interp", ["linear", "hermite"])
def test_helpers_reduce_a_clip_to_the_same_keys_as_this_process(monkeypatch, interp):
    """The channels shared between forked helpers come back as the same keys, in order, as
    when this process reduces them all; a helper that fails leaves its channels to this process."""
    from animcli.forked import can_fork
    from animcli.reduction import clip_reducer

    if not can_fork():
        pytest.skip("no forked helpers on this platform")
    rng = np.random.default_rng(4)
    t = np.arange(300) / 30.0
    channels = {f"c{i}": ScalarChannel(t, np.cumsum(rng.normal(size=300)), "linear") for i in range(5)}
    drift = np.cumsum(rng.normal(size=(300, 4)) * 0.05, axis=0)
    channels["r"] = RotationChannel(t, drift + np.array([1.0, 0, 0, 0]), "slerp")
    clip = Clip.from_channels(channels, fps=30.0)

    def keys(reduced):
        return {name: (ch.key_times.tolist(), ch.modes) for name, ch in reduced.channels.items()}

    monkeypatch.setattr(clip_reducer, "PARALLEL_WORK", 10**12)
    alone = keys(reduce_clip(clip, interp=interp)[0])
    monkeypatch.setattr(clip_reducer, "PARALLEL_WORK", 0)
    assert keys(reduce_clip(clip, interp=interp)[0]) == alone

    def failing(index, interp):
        if index == 2:
            raise RuntimeError("a helper's failure")
        return real(index, interp)

    real = clip_reducer._job
    monkeypatch.setattr(clip_reducer, "_job", failing)
    assert keys(reduce_clip(clip, interp=interp)[0]) == alone


def test_reduce_writes_the_skeleton_and_render_as_they_were_given() -> None:
    """reduce rewrote the skeleton with every default filled in (scale on a 2D joint, colours, draw
    lists): a reduced clip now diffs cleanly against its source there (issue 26)."""
    text = (ROOT / "examples" / "arm.yaml").read_text()
    reduced, _ = reduce_clip(loads(text, "arm.yaml"))
    written = dump(reduced)
    given = text[text.index("skeleton:") :].rstrip()
    assert written.rstrip().endswith(given)
    again = loads(written, "again.yaml")
    assert [j.name for j in again.skeleton.joints] == ["body", "head", "uarm", "larm"]  # type: ignore[union-attr]
    imported = dump(read_clip(str(CORPUS / "bvh" / "bvhio_example.bvh")))
    assert "scale:" not in imported and "color:" not in imported  # the defaults, not filled in
