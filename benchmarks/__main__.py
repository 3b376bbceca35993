"""``make bench``: animcli against its peers, measured side by side in one run.

Ratios are the peer's time over ours (higher is better); each time is the median of 5 runs
after a warm-up. Peers are test-only dependencies. Also reports the checks of the
performance issue that are not ratios (streaming memory), and the large-clips issue's limits
(``python -m benchmarks large`` runs only those), and ``reduce`` against Douglas–Peucker and
gltf-transform (``python -m benchmarks reduce``), and issue 25's limits for hostile and dense
files (``python -m benchmarks hostile``).
"""

from __future__ import annotations

import platform
import sys
import time

import numpy as np

from . import (
    bvh_cases,
    curves_cases,
    gltf_cases,
    hostile_checks,
    kinematics_cases,
    large_clip_checks,
    output_cases,
    path_cases,
    reduce_cases,
)
from .checks import checks
from .harness import header, row


def main() -> int:
    import scipy

    only = sys.argv[1:]
    rng = np.random.default_rng(0)
    print(f"animcli benchmarks, {time.strftime('%Y-%m-%d %H:%M')}, {platform.machine()}, "
          f"{platform.python_implementation()} {platform.python_version()}, numpy {np.__version__}, "
          f"scipy {scipy.__version__}")  # fmt: skip
    print(header())
    missed = 0
    with output_cases.tempdir() as folder:
        groups = {
            "curves": lambda: [*curves_cases.scalar_cases(rng), curves_cases.bezier_case(rng)],
            "rotations": lambda: curves_cases.rotation_cases(rng),
            "kinematics": lambda: kinematics_cases.cases(rng),
            "gltf": lambda: [gltf_cases.import_case()],
            "bvh": lambda: bvh_cases.cases(folder),
            "paths": lambda: path_cases.cases(),
            "output": lambda: [output_cases.csv_case(rng, folder), output_cases.render_case(folder),
                               output_cases.startup_case(folder)],
            "video": lambda: [output_cases.video_case(folder)],
        }  # fmt: skip
        for name, make in groups.items():
            if only and name not in only:
                continue
            for case in make():
                line, ok = row(case)
                missed += not ok
                print(line, flush=True)
        if not only or "checks" in only:
            print()
            for line in checks(folder):
                print(line, flush=True)
        if not only or "bvh" in only:
            for line in bvh_cases.checks(folder):
                print(line, flush=True)
        if not only or "large" in only:
            print()
            for line in large_clip_checks.checks(folder):
                print(line, flush=True)
        if not only or "paths" in only:
            for line in path_cases.checks():
                print(line, flush=True)
        if not only or "reduce" in only:
            for line in reduce_cases.report(folder):
                print(line, flush=True)
        if not only or "hostile" in only:
            print()
            for line in hostile_checks.checks(folder):
                print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
