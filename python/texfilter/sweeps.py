"""Sweeps: every combination of textures x scenes x sizes x camera paths x filters,
measured against the supersampled reference, as one table.

Each (texture, scene, size, camera path) has one reference (one per frame along a path),
computed once and shared by all the filters measured against it. Along a camera path a
row holds the mean of each measure over the frames and the shimmer (``temporal_error``)
that ``texfilter compare --camera-path`` reports for the same frames. Locally the tasks run on a thread pool (the native calls
release the GIL and run on all cores); with ``backend="ray"`` every reference and every
measurement is a Ray task, the references travel through Ray's object store, and a task
whose worker dies is retried by Ray (a task that still fails is a row with its ``error``,
never a lost row).

The command line reads the same keywords from a TOML file::

    texfilter-sweep sweep.toml            # or: python -m texfilter sweep.toml

    # sweep.toml
    textures = ["checker", "photos/brick.png"]
    filters = ["trilinear", "aniso16", "ewa"]
    scenes = ["grazing-plane", "tunnel"]
    sizes = [[256, 256]]
    camera_paths = ["none", "dolly"]   # "none": the scene's camera; dolly, strafe, orbit
    frames = 8
    spp = 256
    out = "sweep.parquet"
"""

from __future__ import annotations

import itertools
import os
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np

from . import _native

#: The columns of a sweep's table, in order.
COLUMNS = [
    "texture",
    "scene",
    "width",
    "height",
    "camera_path",
    "frames",
    "filter",
    "spp",
    "psnr_covered",
    "psnr_all",
    "ssim",
    "ssim_all",
    "mae",
    "mae_all",
    "flip",
    "flip_all",
    "temporal_error",
    "texels_per_pixel",
    "render_ms",
    "error",
]

#: The texture name that means "the scene's own texture" (the checker of the built-ins).
SCENE_TEXTURE = "checker"


def sweep(
    textures: Sequence[str] = (SCENE_TEXTURE,),
    filters: Sequence[str] = ("trilinear",),
    scenes: Sequence[str] = ("grazing-plane",),
    sizes: Sequence[Tuple[int, int]] = ((256, 256),),
    camera_paths: Sequence[Optional[str]] = (None,),
    frames: int = 8,
    spp: int = _native.DEFAULT_SPP,
    pixel_filter: str = "gaussian",
    seed: int = _native.DEFAULT_SEED,
    color: str = "srgb",
    backend: str = "local",
    address: Optional[str] = None,
    workers: Optional[int] = None,
    max_retries: int = 3,
    out: Optional[str] = None,
    progress: bool = False,
    _kill_worker_once: Optional[str] = None,
):
    """Measures every combination and returns one table: a pandas DataFrame when pandas is
    installed, else a list of dicts; with ``out=`` also writes it (``.csv``, or
    ``.parquet`` with pyarrow).

    textures: image files, or ``"checker"`` for the scene's own texture. filters: names as
    ``texfilter render --filter`` takes them. scenes: built-in names or scene files.
    sizes: ``(width, height)`` pairs. camera_paths: ``None`` (the scene's camera, one
    frame) or ``"dolly"``, ``"strafe"``, ``"orbit"`` (``frames`` frames along the path, as
    ``texfilter compare --camera-path``: the row's measures are means over the frames and
    ``temporal_error`` is the shimmer). spp, pixel_filter, seed: the reference's.
    backend: ``"local"`` (threads, all cores) or ``"ray"`` (``address`` of a cluster, or
    a local Ray started for the call and stopped after it). ``_kill_worker_once`` is a
    test hook: a file path; the first measurement task to find it missing creates it and
    kills its own worker process, so a test sees Ray retry it.
    """
    spec = _Spec(
        textures=[str(t) for t in textures],
        filters=[_check_filter(f) for f in filters],
        scenes=[str(s) for s in scenes],
        sizes=[_check_size(s) for s in sizes],
        camera_paths=[_check_camera_path(p) for p in camera_paths],
        frames=_check_frames(frames),
        spp=int(spp),
        pixel_filter=pixel_filter,
        seed=int(seed),
        color=color,
    )
    if out is not None:
        _check_out(str(out))
    if backend == "local":
        rows = _run_local(spec, workers, progress)
    elif backend == "ray":
        rows = _run_ray(spec, address, max_retries, progress, _kill_worker_once)
    else:
        raise ValueError(f"unknown backend '{backend}' (expected local or ray)")
    table = _table(rows)
    if out is not None:
        write_table(table, str(out))
    return table


class _Spec:
    """The validated sweep: what to measure, and the reference's settings."""

    def __init__(self, **kw: Any) -> None:
        self.__dict__.update(kw)
        if not (self.textures and self.filters and self.scenes and self.sizes):
            raise ValueError("textures, filters, scenes and sizes must each name at least one")

    def groups(self) -> List[Tuple[str, str, Tuple[int, int], Optional[str]]]:
        """Each (texture, scene, size, camera path): one reference."""
        return list(itertools.product(self.textures, self.scenes, self.sizes, self.camera_paths))

    def reference_args(self) -> Dict[str, Any]:
        return dict(spp=self.spp, pixel_filter=self.pixel_filter, seed=self.seed, color=self.color)


def _check_filter(name: str) -> str:
    _native.Sampler(name)  # raises ValueError naming the filter and listing the good ones
    return str(name)


def _check_size(size: Any) -> Tuple[int, int]:
    if isinstance(size, str) and "x" in size:
        size = size.lower().split("x")
    try:
        w, h = (int(v) for v in size)
    except (TypeError, ValueError):
        raise ValueError(f"size {size!r} is not a (width, height) pair") from None
    if w < 1 or h < 1:
        raise ValueError(f"size {w}x{h}: both sides must be at least 1")
    return (w, h)


#: The camera paths a sweep takes besides ``None`` (the names `compare --camera-path` takes).
CAMERA_PATHS = ("dolly", "strafe", "orbit")


def _check_camera_path(path: Optional[str]) -> Optional[str]:
    if path in (None, "", "none"):
        return None
    if path not in CAMERA_PATHS:
        raise ValueError(f"unknown camera path '{path}' (expected none, {', '.join(CAMERA_PATHS)})")
    return str(path)


def _check_frames(frames: Any) -> int:
    try:
        n = int(frames)
    except (TypeError, ValueError):
        raise ValueError(f"frames {frames!r} is not a whole number") from None
    if n != frames or not 2 <= n <= 1024:
        raise ValueError(f"{frames} frames: a camera path needs 2 to 1024")
    return n


def _check_out(out: str) -> None:
    if not (out.endswith(".csv") or out.endswith(".parquet")):
        raise ValueError(f"out '{out}': the table is written as .csv or .parquet")
    parent = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(parent):
        raise FileNotFoundError(f"{out}: directory {parent} does not exist")


def _texture_arg(texture: str) -> Optional[str]:
    return None if texture == SCENE_TEXTURE else texture


#: One reference frame: (8-bit RGBA, fully covered mask, the keywords that placed its
#: camera), plain arrays and a dict, so they pickle and travel through Ray's object store;
#: the filters' frames are rendered from the same cameras.
Frame = Tuple[np.ndarray, np.ndarray, Dict[str, Any]]


def _cameras(scene: str, path: Optional[str], frames: int) -> List[Dict[str, Any]]:
    """The keywords that place each frame's camera: ``[{}]`` for the scene's own camera,
    else the path's eye and target per frame (`compare --camera-path`'s cameras)."""
    if path is None:
        return [{}]
    return [dict(eye=eye, target=target) for eye, target in _native.camera_path(scene, path, frames)]


def reference_task(
    texture: str,
    scene: str,
    size: Tuple[int, int],
    args: Dict[str, Any],
    path: Optional[str] = None,
    frames: int = 8,
) -> List[Frame]:
    """The reference of one group: one frame for the scene's camera, ``frames`` frames
    along a camera path."""
    out = []
    for camera in _cameras(scene, path, frames):
        ref = _native.reference(scene, size=size, texture=_texture_arg(texture), **camera, **args)
        out.append((ref.rgba8(), ref.fully_covered, camera))
    return out


def measure_task(
    texture: str,
    scene: str,
    size: Tuple[int, int],
    filter: str,
    color: str,
    spp: int,
    reference: List[Frame],
    path: Optional[str] = None,
) -> Dict[str, Any]:
    """One row: `filter`'s render of the group measured against its reference, frame by
    frame along a camera path (then each measure is the mean over the frames, the render
    time is per frame, and `temporal_error` is the shimmer)."""
    images, scores, texels, ms = [], [], [], 0.0
    for ref8, mask, camera in reference:
        start = time.perf_counter()
        img = _native.render(scene, filter, size=size, texture=_texture_arg(texture), color=color, **camera)
        ms += (time.perf_counter() - start) * 1e3
        images.append(img.rgba8())
        scores.append(_native.score(images[-1], ref8, mask))
        texels.append(float(img.texels[mask].mean()) if mask.any() else float("nan"))
    row: Dict[str, Any] = dict(
        texture=texture,
        scene=scene,
        width=size[0],
        height=size[1],
        camera_path=path,
        frames=len(images),
        filter=filter,
        spp=spp,
    )
    row.update({key: _mean([s[key] for s in scores]) for key in scores[0]})
    row["temporal_error"] = (
        None
        if path is None
        else _native.temporal_error(images, [r for r, _, _ in reference], [m for _, m, _ in reference])
    )
    row["texels_per_pixel"] = _mean(texels)
    row["render_ms"] = ms / len(images)
    row["error"] = None
    return row


def _mean(values: List[Optional[float]]) -> Optional[float]:
    """The mean, summed in frame order as `compare` sums its mean PSNR; None when a frame
    has no value (a measure undefined on it)."""
    if any(v is None for v in values):
        return None
    return sum(values) / len(values)


def _error_row(texture, scene, size, path, filter, spp, error: BaseException) -> Dict[str, Any]:
    row = {c: None for c in COLUMNS}
    row.update(
        texture=texture,
        scene=scene,
        width=size[0],
        height=size[1],
        camera_path=path,
        filter=filter,
        spp=spp,
        error=f"{type(error).__name__}: {error}",
    )
    return row


def _run_local(spec: _Spec, workers: Optional[int], progress: bool) -> List[Dict[str, Any]]:
    groups = spec.groups()
    workers = workers or os.cpu_count() or 1
    with ThreadPoolExecutor(max_workers=workers) as pool:
        refs = list(
            pool.map(
                lambda g: _try(reference_task, g[0], g[1], g[2], spec.reference_args(), g[3], spec.frames),
                groups,
            )
        )
        jobs = []
        for (texture, scene, size, path), ref in zip(groups, refs):
            for f in spec.filters:
                if isinstance(ref, BaseException):
                    jobs.append(pool.submit(lambda e=ref: e))
                else:
                    jobs.append(
                        pool.submit(_try, measure_task, texture, scene, size, f, spec.color, spec.spp, ref, path)
                    )
        rows = []
        keys = [(t, s, z, p, f) for (t, s, z, p) in groups for f in spec.filters]
        for i, (job, key) in enumerate(zip(jobs, keys)):
            r = job.result()
            rows.append(_error_row(*key, spec.spp, r) if isinstance(r, BaseException) else r)
            if progress:
                print(f"sweep: {i + 1}/{len(jobs)}", flush=True)
    return rows


def _try(f, *args):
    """`f(*args)`, or the exception it raised (a row is reported, never lost)."""
    try:
        return f(*args)
    except Exception as e:  # noqa: BLE001 - every failure becomes the row's error
        return e


def _run_ray(
    spec: _Spec,
    address: Optional[str],
    max_retries: int,
    progress: bool,
    kill_once: Optional[str],
) -> List[Dict[str, Any]]:
    try:
        import ray
    except ImportError as e:
        raise ImportError("backend='ray' needs Ray: pip install 'texfilter[ray]'") from e
    started = False
    if not ray.is_initialized():
        if address is None:
            ray.init(num_cpus=os.cpu_count() or 1, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
        started = True
    try:
        opts = dict(max_retries=max_retries, retry_exceptions=False)
        ref_remote = ray.remote(**opts)(reference_task)
        measure_remote = ray.remote(**opts)(_measure_maybe_killed)
        groups = spec.groups()
        ref_objs = [ref_remote.remote(t, s, z, spec.reference_args(), p, spec.frames) for (t, s, z, p) in groups]
        pending = []
        for (texture, scene, size, path), ref in zip(groups, ref_objs):
            for f in spec.filters:
                key = (texture, scene, size, path, f)
                obj = measure_remote.remote(texture, scene, size, f, spec.color, spec.spp, ref, path, kill_once)
                pending.append((key, obj))
        rows = []
        for i, (key, obj) in enumerate(pending):
            try:
                rows.append(ray.get(obj))
            except Exception as e:  # noqa: BLE001 - a task that failed after its retries
                cause = getattr(e, "cause", None) or e
                rows.append(_error_row(*key, spec.spp, cause))
            if progress:
                print(f"sweep (ray): {i + 1}/{len(pending)}", flush=True)
        return rows
    finally:
        if started:
            ray.shutdown()


def _measure_maybe_killed(texture, scene, size, filter, color, spp, reference, path, kill_once):
    """`measure_task`, after the test hook: the first task to find `kill_once` missing
    creates it and exits its worker process (as a crashed or preempted worker would)."""
    if kill_once is not None and not os.path.exists(kill_once):
        with open(kill_once, "w") as f:
            f.write(str(os.getpid()))
        os._exit(1)
    return measure_task(texture, scene, size, filter, color, spp, reference, path)


def _table(rows: List[Dict[str, Any]]):
    rows = [{c: r.get(c) for c in COLUMNS} for r in rows]
    try:
        import pandas as pd
    except ImportError:
        return rows
    return pd.DataFrame(rows, columns=COLUMNS)


def write_table(table: Any, out: str) -> None:
    """Writes a sweep's table as CSV or Parquet (by the extension)."""
    if out.endswith(".parquet"):
        try:
            import pandas as pd
        except ImportError as e:
            raise ImportError("writing Parquet needs pandas and pyarrow: pip install 'texfilter[parquet]'") from e
        frame = table if isinstance(table, pd.DataFrame) else pd.DataFrame(table, columns=COLUMNS)
        frame.to_parquet(out, index=False)
        return
    import csv

    records = table.to_dict("records") if hasattr(table, "to_dict") else table
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in records:
            w.writerow({k: ("" if _missing(v) else v) for k, v in r.items()})


def _missing(v: Any) -> bool:
    return v is None or (isinstance(v, float) and v != v)


def load_sweep_file(path: str) -> Dict[str, Any]:
    """The keywords of `sweep` from a TOML file (unknown keys are errors)."""
    try:
        import tomllib  # Python 3.11+
    except ImportError:  # pragma: no cover - Python 3.9 and 3.10
        import tomli as tomllib  # type: ignore[no-redef]
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: no such sweep file")
    with open(path, "rb") as f:
        try:
            spec = tomllib.load(f)
        except tomllib.TOMLDecodeError as e:
            raise ValueError(f"{path}: not valid TOML: {e}") from None
    allowed = {
        "textures", "filters", "scenes", "sizes", "camera_paths", "frames", "spp", "pixel_filter",
        "seed", "color", "backend", "address", "workers", "max_retries", "out",
    }
    unknown = sorted(set(spec) - allowed)
    if unknown:
        raise ValueError(f"{path}: unknown keys {', '.join(unknown)} (expected {', '.join(sorted(allowed))})")
    base = os.path.dirname(os.path.abspath(path))
    if "textures" in spec:
        spec["textures"] = [
            t if t == SCENE_TEXTURE or os.path.isabs(t) else os.path.join(base, t) for t in spec["textures"]
        ]
    return spec


def main(argv: Optional[Iterable[str]] = None) -> int:
    """`texfilter-sweep SWEEP.toml [--backend ray] [--out FILE]`: exit 0, or 2 on bad input."""
    import argparse
    import sys

    p = argparse.ArgumentParser(prog="texfilter-sweep", description="Run a texfilter sweep from a TOML file.")
    p.add_argument("sweep_file")
    p.add_argument("--backend", choices=["local", "ray"])
    p.add_argument("--address", help="Ray cluster address (default: a local Ray for this run)")
    p.add_argument("--out", help="write the table here (.csv or .parquet)")
    a = p.parse_args(list(argv) if argv is not None else None)
    try:
        spec = load_sweep_file(a.sweep_file)
        for k in ("backend", "address", "out"):
            if getattr(a, k) is not None:
                spec[k] = getattr(a, k)
        table = sweep(progress=True, **spec)
    except (ValueError, FileNotFoundError) as e:
        print(f"texfilter-sweep: error: {e}", file=sys.stderr)
        return 2
    if hasattr(table, "to_string"):
        print(table.drop(columns=["error"]).to_string(index=False))
    else:
        for r in table:
            print(r)
    return 0
