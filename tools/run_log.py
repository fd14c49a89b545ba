"""Read a skyrelay run log (run.h5) by the keys of its layout.

The layout (every dataset and attribute with its type, shape, units, description and when it
is present) is defined once in skyrelay's C++ and exported as run_log_layout.json beside this
file (`skyrelay info --layout`); the tools name entries by key, e.g. "sim.position_m" or
"plan_attr.r_min_bits", never by a path of their own.

    import run_log
    with h5py.File("out/run.h5") as f:
        p = run_log.get(f, "sim.position_m")          # (T, 3) numpy array, metres
        print(run_log.units("sim.position_m"))         # "m"
"""
import json
import os

import numpy as np

_HERE = os.path.dirname(os.path.abspath(__file__))
with open(os.path.join(_HERE, "run_log_layout.json"), encoding="utf-8") as _f:
    LAYOUT = json.load(_f)
ENTRIES = {e["key"]: e for e in LAYOUT["entries"]}


def _entry(key):
    try:
        return ENTRIES[key]
    except KeyError:
        raise KeyError("no entry %r in the run log layout" % key) from None


def _text(value):
    # Logs before layout version 2 wrote fixed-length strings, which h5py returns as bytes.
    return value.decode() if isinstance(value, bytes) else value


def has(f, key):
    """True if the open h5py.File `f` holds the entry `key`."""
    e = _entry(key)
    if e["attribute"] is None:
        return e["path"] in f
    obj = f[e["path"]] if e["path"] in f else None
    return obj is not None and e["attribute"] in obj.attrs


def values(ds):
    """A dataset's values, with those equal to its `_FillValue` attribute (a missing value:
    an idle sample, a failed instance) as NaN. skyrelay's files hold no NaN themselves."""
    v = ds[()]
    fill = ds.attrs.get("_FillValue")
    if fill is not None and getattr(v, "dtype", None) is not None and v.dtype.kind == "f":
        v = np.where(v == fill, np.nan, v)
    return v


def get(f, key):
    """The entry `key` of the open h5py.File `f`: a numpy array for a dataset, a number or
    str for an attribute. KeyError if the log does not hold it."""
    e = _entry(key)
    if not has(f, key):
        raise KeyError("%s: the log has no %s (%s)" % (f.filename, key, e["presence"]))
    if e["attribute"] is None:
        return values(f[e["path"]])
    return _text(f[e["path"]].attrs[e["attribute"]])


def units(key):
    """The entry's units: SI, "1" for dimensionless, "" for text."""
    return _entry(key)["units"]


def description(key):
    return _entry(key)["description"]


def is_run_log(f):
    return has(f, "root_attr.skyrelay_version") and has(f, "plan_attr.r_min_bits")
