"""compare.py A B: /final/{x,v,w} of every run in A and B byte for byte."""
import sys, pathlib, h5py, numpy as np
a, b = map(pathlib.Path, sys.argv[1:3])
bad = 0
for fa in sorted(a.glob("*.h5")):
    fb = b / fa.name
    with h5py.File(fa) as A, h5py.File(fb) as B:
        same = all(A["final"][k][:].tobytes() == B["final"][k][:].tobytes() for k in ("x", "v", "w"))
        steps = A["final"].attrs["step"]
        print(f"{fa.name:32s} steps {int(steps):7d} n {A['final']['x'].shape[0]:3d} {'IDENTICAL' if same else 'DIFFERENT'}")
        bad += not same
sys.exit(1 if bad else 0)
