#!/usr/bin/env python3
"""Read a gisim photon map (.hits, docs/photon_map_format.md) into NumPy arrays.

usage: tools/read_photon_map.py MAP.hits      # prints a summary: hits, emitted photons, power, bounces

As a module: read_photon_map(path) -> (records, emitted). Needs numpy (Debian: python3-numpy).
A file that is not a version-1 photon map exits 2, naming it and what is wrong.
"""
import sys

from gisim_tools import cli

cli.require("numpy")
import numpy as np  # noqa: E402

RECORD = np.dtype([("position", "<f4", 3), ("incoming", "<f4", 3), ("power", "<f4", 3),
                   ("photon_id", "<u4"), ("bounce", "<u2"), ("flags", "<u2")])
HEADER = np.dtype([("magic", "S8"), ("version", "<u4"), ("record", "<u4"), ("hits", "<u8"), ("emitted", "<u8")])


def read_photon_map(path):
    """Returns (records, emitted): a structured array of RECORD and the photons emitted (0: unknown)."""
    with open(path, "rb") as f:
        raw = f.read()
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
    ap = cli.parser(__doc__)
    ap.add_argument("map", metavar="MAP.hits", help="a photon map written by gisim (a scenario's `outputs`)")
    args = ap.parse_args()
    cli.existing_file(args.map, "MAP.hits")
    try:
        hits, emitted = read_photon_map(args.map)
    except (OSError, ValueError) as e:
        cli.fail(str(e))
    power = hits["power"].sum(axis=0)
    print(f"{args.map}: {len(hits)} hits from {emitted} emitted photons; stored power {power} W (RGB); "
          f"bounces {np.bincount(hits['bounce']).tolist()}")


if __name__ == "__main__":
    sys.exit(main())
