# Manual check that ParaView reads our XDMF sidecars exactly (not run by ctest: ParaView is not a
# build dependency). Needs Debian packages paraview, python3-paraview and python3-h5py:
#   pvbatch tests/fields/check_xdmf_paraview.py xdmf2 run.xmf ...   # ParaView's "XDMF Reader"
#   pvbatch tests/fields/check_xdmf_paraview.py xdmf3 run.xmf ...   # ParaView's "Xdmf3ReaderS"
# For each file: the mesh bounds equal the first/last grid edges (1D: x from 0 to 1), and every
# cell array <name>, <name>_error, <name>_count equals its HDF5 dataset element by element.
# Exits non-zero if any file fails.
import sys, os, re
import numpy as np, h5py
from paraview.simple import XDMFReader, Xdmf3ReaderS
kind = sys.argv[1]
failures = 0
for fn in map(os.path.abspath, sys.argv[2:]):
    r = XDMFReader(FileNames=[fn]) if kind == "xdmf2" else Xdmf3ReaderS(FileName=[fn])
    r.UpdatePipeline()
    d = r.GetClientSideObject().GetOutputDataObject(0)
    if d.IsA("vtkMultiBlockDataSet"): d = d.GetBlock(0)
    h5 = os.path.join(os.path.dirname(fn), re.search(r'>([^<:]+):/grid/z_edges<', open(fn).read()).group(1))
    ok = True
    with h5py.File(h5, "r") as f:
        z = f["grid/z_edges"][()]; x = f["grid/x_edges"][()] if "x_edges" in f["grid"] else np.array([0.0, 1.0])
        b = r.GetDataInformation().GetBounds()
        ok &= b[0] == x[0] and b[1] == x[-1] and b[2] == z[0] and b[3] == z[-1]
        for name, g in f["fields"].items():
            for ds, suffix in (("value", ""), ("error", "_error"), ("count", "_count")):
                if ds not in g: continue
                a = d.GetCellData().GetArray(name + suffix)
                got = np.array([a.GetTuple1(j) for j in range(a.GetNumberOfTuples())])
                want = g[ds][()].reshape(-1).astype(float)
                same = got.shape == want.shape and np.array_equal(got, want, equal_nan=True)
                ok &= same
                if not same: print("  MISMATCH", name + suffix)
    failures += 0 if ok else 1
    print(os.path.basename(fn), kind, d.GetClassName(), d.GetDimensions(), "cells", d.GetNumberOfCells(), "arrays", d.GetCellData().GetNumberOfArrays(), "OK" if ok else "FAIL")
sys.exit(1 if failures else 0)
