"""Backend of the h5info/h5read stand-ins that let the tests run tools/matlab/read_run.m
under GNU Octave, which has no HDF5 API of its own. It reproduces MATLAB's documented
behaviour of those two functions for the types a skyrelay log uses:
  - h5read returns a dataset with its dimensions reversed (HDF5 is row-major, MATLAB
    column-major): a (T, 3) dataset arrives as 3 x T, a (N,) dataset as N x 1; the class
    follows the stored type (double, int64, ...);
  - h5info lists groups (full path names), datasets (Dataspace.Size reversed) and
    attributes; a variable-length string attribute's Value is a 1 x 1 cell holding a char
    row vector, a numeric scalar attribute's Value is that number in its class.

  python3 h5_for_octave.py info FILE            prints Octave code that sets `result`
  python3 h5_for_octave.py read FILE PATH OUT   writes the data to OUT (column-major order of
                                                the reversed shape) and prints `cls` and `dims`
"""
import sys

import h5py
import numpy as np

CLASSES = {np.dtype("float64"): "double", np.dtype("float32"): "single",
           np.dtype("int64"): "int64", np.dtype("int32"): "int32", np.dtype("int8"): "int8",
           np.dtype("uint64"): "uint64", np.dtype("uint32"): "uint32", np.dtype("uint8"): "uint8"}


def char(text):
    data = text.encode("utf-8")
    if not data:
        return "''"
    return "char([" + " ".join(str(b) for b in data) + "])"


def value(obj, name):
    """An attribute's value as an Octave expression, as MATLAB's h5info gives it."""
    attr_id = obj.attrs.get_id(name)
    tid = attr_id.get_type()
    if isinstance(tid, (h5py.h5t.TypeReferenceID, h5py.h5t.TypeVlenID, h5py.h5t.TypeCompoundID)):
        return "[]"  # dimension-scale bookkeeping (object references): not used here
    v = obj.attrs[name]
    if isinstance(v, (str, bytes)):
        return "{" + char(v if isinstance(v, str) else v.decode("utf-8")) + "}"
    a = np.asarray(v)
    if a.dtype.kind in "OSU":
        items = [x if isinstance(x, str) else x.decode("utf-8") for x in a.ravel()]
        return "{" + ", ".join(char(x) for x in items) + "}"
    cls = CLASSES[a.dtype]
    numbers = " ".join(repr(float(x)) if a.dtype.kind == "f" else str(int(x))
                       for x in a.ravel(order="C"))
    if a.ndim == 0:
        return f"{cls}({numbers})"
    dims = list(reversed(a.shape)) + ([1] if a.ndim == 1 else [])
    return f"reshape({cls}([{numbers}]), [{' '.join(map(str, dims))}])"


def attributes(obj):
    names = list(obj.attrs.keys())
    if not names:
        return "struct('Name', {}, 'Datatype', {}, 'Value', {})"
    return ("struct('Name', {" + ", ".join(char(n) for n in names) + "}, 'Datatype', {" +
            ", ".join("[]" for _ in names) + "}, 'Value', {" +
            ", ".join(value(obj, n) for n in names) + "})")


def group(g):
    datasets = [(n, x) for n, x in g.items() if isinstance(x, h5py.Dataset)]
    groups = [x for x in g.values() if isinstance(x, h5py.Group)]
    if datasets:
        ds = ("struct('Name', {" + ", ".join(char(n) for n, _ in datasets) +
              "}, 'Dataspace', {" +
              ", ".join("struct('Size', [" + " ".join(str(s) for s in reversed(x.shape)) +
                        "])" for _, x in datasets) +
              "}, 'Attributes', {" + ", ".join(attributes(x) for _, x in datasets) + "})")
    else:
        ds = "struct('Name', {}, 'Dataspace', {}, 'Attributes', {})"
    if groups:
        gs = "[" + "; ".join(group(x) for x in groups) + "]"
    else:
        gs = ("struct('Name', {}, 'Groups', {}, 'Datasets', {}, 'Attributes', {})")
    # struct() with a cell argument builds a struct array, so each field is wrapped once.
    return ("struct('Name', " + char(g.name) + ", 'Groups', {" + gs + "}, 'Datasets', {" +
            ds + "}, 'Attributes', {" + attributes(g) + "})")


def main(argv):
    if argv[1] == "info":
        with h5py.File(argv[2], "r") as f:
            print("result = " + group(f) + ";")
        return 0
    if argv[1] == "read":
        with h5py.File(argv[2], "r") as f:
            a = np.asarray(f[argv[3]][()])
        if a.dtype.kind in "OSU":
            raise SystemExit("h5_for_octave: string datasets are not supported")
        a.ravel(order="C").tofile(argv[4])
        dims = list(reversed(a.shape)) + ([1] if a.ndim == 1 else [])
        print(f"cls = '{CLASSES[a.dtype]}'; dims = [{' '.join(map(str, dims))}];")
        return 0
    raise SystemExit("usage: h5_for_octave.py info FILE | read FILE PATH OUT")


if __name__ == "__main__":
    sys.exit(main(sys.argv))
