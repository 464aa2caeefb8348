#!/usr/bin/env python3
"""Read a gisim photon map (.hits, docs/photon_map_format.md) into NumPy arrays.

    python3 tools/read_photon_map.py MAP.hits      # prints a summary
"""
import sys

import numpy as np

RECORD = np.dtype([("position", "<f4", 3), ("incoming", "<f4", 3), ("power", "<f4", 3),
                   ("photon_id", "<u4"), ("bounce", "<u2"), ("flags", "<u2")])
HEADER = np.dtype([("magic", "S8"), ("version", "<u4"), ("record", "<u4"), ("hits", "<u8"), ("emitted", "<u8")])


def read_photon_map(path):
    """Returns (records, emitted): a structured array of RECORD and the photons emitted (0: unknown)."""
    raw = open(path, "rb").read()
    if len(raw) < HEADER.itemsize:
        raise ValueError(f"{path}: shorter than the 32-byte header")
    h = np.frombuffer(raw[:HEADER.itemsize], HEADER)[0]
    if h["magic"] != b"GSPMAP01" or h["version"] != 1 or h["record"] != RECORD.itemsize:
        raise ValueError(f"{path}: not a version-1 gisim photon map")
    body = raw[HEADER.itemsize:]
    if len(body) != int(h["hits"]) * RECORD.itemsize:
        raise ValueError(f"{path}: header says {int(h['hits'])} hits, file holds {len(body)} record bytes")
    return np.frombuffer(body, RECORD), int(h["emitted"])


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    hits, emitted = read_photon_map(sys.argv[1])
    power = hits["power"].sum(axis=0)
    print(f"{sys.argv[1]}: {len(hits)} hits from {emitted} emitted photons; stored power {power} W (RGB); "
          f"bounces {np.bincount(hits['bounce']).tolist()}")


if __name__ == "__main__":
    main()
