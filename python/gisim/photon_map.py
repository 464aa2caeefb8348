"""A gisim photon map file (.hits, docs/photon_map_format.md) read into NumPy."""
import os

import numpy as np

from ._errors import BadInput

MAGIC = b"GSPMAP01"
VERSION = 1
RECORD = np.dtype([("position", "<f4", 3), ("incoming", "<f4", 3), ("power", "<f4", 3),
                   ("photon_id", "<u4"), ("bounce", "<u2"), ("flags", "<u2")])
HEADER = np.dtype([("magic", "S8"), ("version", "<u4"), ("record", "<u4"), ("hits", "<u8"), ("emitted", "<u8")])


class PhotonMap:
    """One frame's photon map: `hits` (a structured array of RECORD, sorted by photon id and bounce)
    and `emitted` (the photons emitted in the frame; 0: unknown). `path` is the file read."""

    def __init__(self, hits, emitted, path=None):
        self.hits, self.emitted, self.path = hits, int(emitted), path

    def __len__(self):
        return len(self.hits)

    @property
    def position(self):
        """(N, 3) float32, scene units."""
        return self.hits["position"]

    @property
    def incoming(self):
        """(N, 3) float32, the unit direction the photon travelled."""
        return self.hits["incoming"]

    @property
    def power(self):
        """(N, 3) float32, watts (RGB)."""
        return self.hits["power"]

    @property
    def photon_id(self):
        return self.hits["photon_id"]

    @property
    def bounce(self):
        """Interactions before the hit was stored."""
        return self.hits["bounce"]

    def total_power(self):
        """The stored power summed over the hits, watts (RGB)."""
        return self.hits["power"].astype(np.float64).sum(axis=0)

    def __repr__(self):
        return f"PhotonMap({len(self)} hits from {self.emitted} emitted photons{', ' + self.path if self.path else ''})"


def read_photon_map(path):
    """Reads a .hits file; BadInput naming the file and what is wrong when it is not a version-1 map."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as e:
        raise BadInput(f"{path}: cannot read the photon map ({e.strerror})") from e
    if len(raw) < HEADER.itemsize:
        raise BadInput(f"{path}: {len(raw)} bytes, shorter than the {HEADER.itemsize}-byte photon-map header")
    h = np.frombuffer(raw[:HEADER.itemsize], HEADER)[0]
    if h["magic"] != MAGIC:
        raise BadInput(f"{path}: not a gisim photon map (magic {bytes(h['magic'])!r}, expected {MAGIC!r})")
    if h["version"] != VERSION or h["record"] != RECORD.itemsize:
        raise BadInput(f"{path}: photon-map version {int(h['version'])} with {int(h['record'])}-byte records; "
                       f"this package reads version {VERSION} with {RECORD.itemsize}-byte records")
    body = raw[HEADER.itemsize:]
    if len(body) != int(h["hits"]) * RECORD.itemsize:
        raise BadInput(f"{path}: the header says {int(h['hits'])} hits ({int(h['hits']) * RECORD.itemsize} bytes), "
                       f"the file holds {len(body)} record bytes")
    return PhotonMap(np.frombuffer(body, RECORD), int(h["emitted"]), path)


def estimate_irradiance(photon_map, positions, normals, k=50):
    """The k-nearest-neighbour irradiance estimate `gisim query --k K` makes (fixed k, no --scene
    boundary correction), in NumPy: at each point, the photons arriving from the front of its
    normal, r_k the distance to the k-th nearest, E = (power of the k-1 nearer ones) / (pi r_k^2).
    Returns (irradiance (N, 3) W per scene unit squared, radius (N,), found (N,)). Brute force: for
    maps and point sets of a few hundred thousand pairs per chunk, as a check or for small studies;
    gisim.query is the reference and the fast path."""
    if k < 3:
        raise BadInput(f"k: {k} neighbours; the k-NN estimate needs k >= 3")
    q = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    n = np.broadcast_to(np.asarray(normals, dtype=np.float64), q.shape)
    pos = photon_map.position.astype(np.float64)
    power = photon_map.power.astype(np.float64)
    incoming = photon_map.incoming.astype(np.float64)
    irradiance = np.zeros((len(q), 3))
    radius = np.zeros(len(q))
    found = np.zeros(len(q), dtype=np.int64)
    for i in range(len(q)):
        front = np.nonzero(incoming @ n[i] < 0)[0]
        if len(front) < 2:
            found[i] = len(front)
            continue
        d2 = ((pos[front] - q[i]) ** 2).sum(axis=1)
        order = np.argsort(d2, kind="stable")
        last = min(k, len(front)) - 1
        if not d2[order[last]] > 0:  # r_k = 0: the first neighbour at a positive distance
            apart = np.nonzero(d2[order] > 0)[0]
            if len(apart) == 0:
                irradiance[i] = np.where(power[front].sum(axis=0) > 0, np.inf, 0.0)
                found[i] = len(front)
                continue
            last = int(apart[0])
        r2 = d2[order[last]]
        irradiance[i] = power[front[order[:last]]].sum(axis=0) / (np.pi * r2)
        radius[i] = np.sqrt(r2)
        found[i] = last + 1
    return irradiance, radius, found
