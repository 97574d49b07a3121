"""texfilter from Python: texture filtering done right, measured, and shown.

The native module does the work (Rust, on all cores, with the GIL released); this package
adds what is easier in Python: metrics as dicts and DataFrames, sweeps over many
combinations on all cores or on a Ray cluster, the `texfilter-sweep` command line.

    >>> import numpy as np, texfilter as tf
    >>> tex = tf.Texture.checker()
    >>> s = tf.Sampler("aniso16")
    >>> uv = np.array([[0.3, 0.3]]); dx = np.array([[16 / 512, 0]]); dy = np.array([[0, 1 / 512]])
    >>> tex.sample(s, uv, dx, dy).shape
    (1, 4)
"""

from __future__ import annotations

import json as _json
from typing import Any, Dict, Optional


def _check_cpu() -> None:
    """Raises ImportError, before the native module's initialization runs, on a CPU without
    the instructions it was compiled for (a build with RUSTFLAGS="-C target-cpu=native"; the
    default build runs on any x86-64 CPU and picks its AVX2 code at run time, so there it
    never fires): the library is loaded with ctypes,
    which runs none of its code, and asked through `texfilter_runs_this_build`, a plain C
    function of scalar code (texfilter::cpu). Without this, the first AVX2 instruction of
    the module's initialization would end the interpreter with SIGILL."""
    import ctypes
    import importlib.util

    spec = importlib.util.find_spec(f"{__name__}._native")
    if spec is None or not spec.origin:
        return  # the import below reports it
    lib = ctypes.CDLL(spec.origin)
    probe = getattr(lib, "texfilter_runs_this_build", None)
    if probe is not None and not probe():
        message = lib.texfilter_unsupported_cpu_message
        message.restype = ctypes.c_char_p
        raise ImportError(message().decode())


_check_cpu()

from . import _native  # noqa: E402
from ._native import (  # noqa: E402
    DEFAULT_SEED,
    DEFAULT_SPP,
    Image,
    Rasterizer,
    Sampler,
    Texture,
    camera_path,
    filter_names,
    reference,
    render,
    scene_names,
    score,
    temporal_error,
    threads,
)
from .sweeps import sweep  # noqa: E402

__version__ = _native.__version__

__all__ = [
    "DEFAULT_SEED",
    "DEFAULT_SPP",
    "Image",
    "Rasterizer",
    "Sampler",
    "Texture",
    "camera_path",
    "compare",
    "filter_names",
    "reference",
    "render",
    "scene_names",
    "score",
    "sweep",
    "temporal_error",
    "threads",
    "to_dataframe",
]


def compare(scene: str = "grazing-plane", **kwargs: Any) -> Dict[str, Any]:
    """`texfilter compare` as a function: every filter (or ``filters=[...]``) and the
    supersampled reference of `scene`, measured. Returns the report's ``metrics.json`` as a
    dict (``result["filters"]`` has one row per filter); with ``out=DIR`` also writes the
    report directory (pictures, tables, index.html). Keywords are the CLI's flags:
    ``size=(w, h)``, ``spp``, ``pixel_filter``, ``lod_bias``, ``lod_bias_curve=[...]``, ...
    With pandas installed, ``to_dataframe(result)`` is the per-filter table."""
    if "filters" in kwargs and isinstance(kwargs["filters"], str):
        kwargs["filters"] = [f for f in kwargs["filters"].split(",") if f.strip()]
    if "out" in kwargs and kwargs["out"] is not None:
        kwargs["out"] = str(kwargs["out"])
    return _json.loads(_native.compare(scene, **kwargs))


def to_dataframe(result: Any):
    """A pandas DataFrame of `compare`'s per-filter rows, of one `score` dict, or of a list
    of such dicts (pandas must be installed: ``pip install texfilter[pandas]``)."""
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - exercised only without pandas
        raise ImportError("to_dataframe needs pandas: pip install pandas") from e
    if isinstance(result, dict) and "filters" in result:
        return pd.DataFrame(result["filters"])
    if isinstance(result, dict):
        return pd.DataFrame([result])
    return pd.DataFrame(list(result))
