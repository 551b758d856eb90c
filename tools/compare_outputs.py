#!/usr/bin/python3
"""Compare two `vggt-edge infer` output files (or an output file and the official outputs of a
fixture): max-abs error, relative RMSE (|got - ref| / |ref|) and Pearson correlation per tensor.

  tools/compare_outputs.py REF.safetensors GOT.safetensors [NAME ...]

NAME defaults to pose_enc depth depth_conf world_points. Needs numpy (Debian: python3-numpy);
reads safetensors directly (8-byte header length, JSON header, raw little-endian data).
"""
import json
import struct
import sys

import numpy as np

DTYPES = {"F32": np.float32, "F16": np.float16, "F64": np.float64, "I64": np.int64, "I32": np.int32}


def load(path):
    with open(path, "rb") as f:
        blob = f.read()
    (n,) = struct.unpack("<Q", blob[:8])
    header = json.loads(blob[8:8 + n])
    data = blob[8 + n:]
    out = {}
    for name, info in header.items():
        if name == "__metadata__":
            continue
        start, end = info["data_offsets"]
        out[name] = np.frombuffer(data[start:end], dtype=DTYPES[info["dtype"]]).reshape(info["shape"]).astype(np.float64)
    return out


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    ref, got = load(argv[1]), load(argv[2])
    names = argv[3:] or ["pose_enc", "depth", "depth_conf", "world_points"]
    print("| tensor | max-abs | rel RMSE | corr |\n|---|---|---|---|")
    for name in names:
        if name not in ref or name not in got:
            sys.exit(f"{name}: missing in {argv[1] if name not in ref else argv[2]}")
        r, g = ref[name].ravel(), got[name].ravel()
        if r.shape != g.shape:
            sys.exit(f"{name}: shapes differ: {ref[name].shape} vs {got[name].shape}")
        d = g - r
        print(f"| {name} | {np.abs(d).max():.3e} | {np.sqrt((d * d).sum() / (r * r).sum()):.3e} | "
              f"{np.corrcoef(g, r)[0, 1]:.6f} |")


if __name__ == "__main__":
    main(sys.argv)
