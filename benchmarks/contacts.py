"""Contact-set generation: the Rust core against the former NumPy/SciPy sampler.

Both run on the same YCB mesh with the same arguments (sets, samples, friction,
seed). The former sampler (``python/pinchgrasp/planning/{_mesh,surface,quality,contacts}.py``
at commit ``e68f510``, before the move to ``grasp_core::planning``) is read from git into a
temporary module, so the comparison needs no copy of it in the package. Each
method runs ``--repeats`` times after one warm-up, alternating; the ratio is
reported as the median with the min-max spread of the per-repeat ratios.

Usage::

    python benchmarks/contacts.py [--object 025_mug] [--count 32] [--fingers 2]
        [--repeats 5] [--ref e68f510] [--out benchmarks/out/contacts.md]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path

import numpy as np

from pinchgrasp.mesh import Mesh
from pinchgrasp.planning._mesh import triangles
from pinchgrasp.planning.contacts import OVERSAMPLE, contact_sets_on

REPO = Path(__file__).resolve().parent.parent
OLD_MODULES = ("_mesh", "quality", "surface", "contacts")


def old_sampler(ref: str) -> tuple[types.ModuleType, types.ModuleType]:
    """Import the former sampler at git `ref`: its `contacts` module and its `_mesh`.

    `_mesh` gives the NumPy triangles the sampler reads; `surface` and `quality` come along.
    """
    folder = Path(tempfile.mkdtemp(prefix="old_contacts_"))
    for name in OLD_MODULES:
        text = subprocess.run(
            ["git", "-C", str(REPO), "show", f"{ref}:python/pinchgrasp/planning/{name}.py"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        for other in OLD_MODULES:
            text = text.replace(f"pinchgrasp.planning.{other} import", f"old_{other} import")
        (folder / f"old_{name}.py").write_text(text)
    sys.path.insert(0, str(folder))
    import old__mesh  # type: ignore[import-not-found]
    import old_contacts  # type: ignore[import-not-found]

    return old_contacts, old__mesh


def shared_dir() -> Path:
    """Return `PINCHGRASP_SHARED`, else `<repo>/../shared`."""
    import os

    return Path(os.environ.get("PINCHGRASP_SHARED", REPO.parent / "shared"))


def main() -> None:
    """Time both samplers, print the table and write it to `--out`."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--object", default="025_mug")
    ap.add_argument("--count", type=int, default=32)
    ap.add_argument("--fingers", type=int, default=2)
    ap.add_argument("--samples", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=5)
    # The last commit with the NumPy/SciPy sampler in the package.
    ap.add_argument("--ref", default="e68f510")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()

    path = shared_dir() / "assets" / "objects" / "ycb" / args.object / "textured.obj"
    mesh = Mesh.load(path)
    tris = triangles(mesh)
    old, old_mesh = old_sampler(args.ref)
    old_tris = old_mesh.triangles(mesh)
    kw = {"seed": 3, "friction": 0.5, "samples": args.samples}

    def run_new() -> tuple[float, int, float]:
        t = time.perf_counter()
        sets = contact_sets_on(tris, args.fingers, args.count, **kw)  # type: ignore[arg-type]
        return time.perf_counter() - t, len(sets), float((sets.quality > 0).mean())

    def run_old() -> tuple[float, int, float]:
        t = time.perf_counter()
        sets = old.contact_sets_on(old_tris, args.fingers, args.count, **kw)
        return time.perf_counter() - t, len(sets), float((sets.quality > 0).mean())

    run_new(), run_old()  # warm-up
    new_t, old_t = [], []
    for _ in range(args.repeats):
        new = run_new()
        prev = run_old()
        new_t.append(new[0])
        old_t.append(prev[0])
    ratios = np.array(old_t) / np.array(new_t)
    lines = [
        "# Contact-set generation: Rust core vs the former NumPy/SciPy sampler",
        "",
        f"Command: `python benchmarks/contacts.py --object {args.object} --count {args.count} "
        f"--fingers {args.fingers} --samples {args.samples} --repeats {args.repeats} "
        f"--ref {args.ref}`",
        "",
        f"Mesh: YCB {args.object} ({len(tris.faces)} triangles); {args.fingers} contacts, "
        f"{args.count} sets asked ({OVERSAMPLE * args.count} formed and bounded; the former "
        f"sampler scores them all), {args.samples} samples, "
        "friction 0.5, seed 3; all cores of this machine for the Rust core.",
        "",
        "| method | median s | min s | max s | sets | force-closure share |",
        "| --- | --- | --- | --- | --- | --- |",
        f"| Rust (grasp_core::planning) | {np.median(new_t):.4f} | {min(new_t):.4f} | "
        f"{max(new_t):.4f} | {new[1]} | {new[2]:.2f} |",
        f"| former NumPy + SciPy | {np.median(old_t):.4f} | {min(old_t):.4f} | "
        f"{max(old_t):.4f} | {prev[1]} | {prev[2]:.2f} |",
        "",
        f"Speed-up (per-repeat ratio old / new): median {np.median(ratios):.1f}x, "
        f"min {ratios.min():.1f}x, max {ratios.max():.1f}x over {args.repeats} repeats.",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out is not None:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
