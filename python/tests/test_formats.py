"""The file formats read without running gisim: photon maps (docs/photon_map_format.md), frame
records, and the errors for files that are not what they claim; and how gisim is found."""
import os
import stat

import numpy as np
import pytest

import gisim
from gisim.photon_map import HEADER, RECORD


def write_map(path, hits, emitted, magic=b"GSPMAP01", version=1, claimed=None):
    header = np.zeros(1, HEADER)
    header[0] = (magic, version, RECORD.itemsize, len(hits) if claimed is None else claimed, emitted)
    path.write_bytes(header.tobytes() + hits.tobytes())
    return path


def some_hits(n):
    hits = np.zeros(n, RECORD)
    hits["position"] = np.arange(3 * n, dtype=np.float32).reshape(n, 3)
    hits["incoming"] = [0, -1, 0]
    hits["power"] = [0.5, 0.25, 0.125]
    hits["photon_id"] = np.arange(n)
    hits["bounce"] = 1
    return hits


def test_a_photon_map_reads_into_numpy_field_by_field(tmp_path):
    m = gisim.read_photon_map(write_map(tmp_path / "m.hits", some_hits(4), emitted=10))
    assert len(m) == 4 and m.emitted == 10
    assert RECORD.itemsize == 44
    assert m.position.shape == (4, 3) and m.position[1].tolist() == [3, 4, 5]
    assert m.incoming[0].tolist() == [0, -1, 0]
    assert m.photon_id.tolist() == [0, 1, 2, 3] and m.bounce.tolist() == [1] * 4
    assert m.total_power().tolist() == [2.0, 1.0, 0.5]


@pytest.mark.parametrize("kind,message", [("magic", "not a gisim photon map"), ("version", "photon-map version 2"),
                                          ("count", "the header says 5 hits"), ("short", "shorter than the 32-byte")])
def test_a_file_that_is_not_a_photon_map_is_bad_input_naming_it(tmp_path, kind, message):
    path = tmp_path / "bad.hits"
    if kind == "short":
        path.write_bytes(b"GSPMAP01")
    else:
        write_map(path, some_hits(3), 3, magic=b"NOTAMAP!" if kind == "magic" else b"GSPMAP01",
                  version=2 if kind == "version" else 1, claimed=5 if kind == "count" else None)
    with pytest.raises(gisim.BadInput, match=message) as e:
        gisim.read_photon_map(path)
    assert str(path) in str(e.value)


def test_frame_records_flatten_into_columns(tmp_path):
    path = tmp_path / "frames.jsonl"
    path.write_text('{"cell":0,"frame":0,"budget":{"emitted":10},"link_bytes":[1,2]}\n'
                    '{"cell":0,"frame":1,"budget":{"emitted":10},"link_bytes":[3,4]}\n')
    frames = gisim.read_frames(path)
    assert list(frames["frame"]) == [0, 1] and list(frames["budget.emitted"]) == [10, 10]
    assert frames["link_bytes"][1] == [3, 4]
    path.write_text('{"cell":0}\n{"cell":\n')
    with pytest.raises(gisim.BadInput, match="line 2: not a JSON frame record"):
        gisim.read_frames(path)


def test_a_folder_gisim_did_not_write_is_refused(tmp_path):
    with pytest.raises(gisim.BadInput, match="not a results folder gisim wrote"):
        gisim.load(tmp_path)
    with pytest.raises(gisim.BadInput, match="no such results folder"):
        gisim.load(tmp_path / "nowhere")


def test_gisim_is_found_as_the_tools_find_it(tmp_path, monkeypatch):
    fake = tmp_path / "gisim"
    fake.write_text("#!/bin/sh\n")
    with pytest.raises(gisim.BadInput, match="not an executable file"):
        gisim.find_gisim(str(fake))
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    assert gisim.find_gisim(str(fake)) == str(fake)
    monkeypatch.setenv("GISIM", str(fake))
    assert gisim.find_gisim() == str(fake)
    monkeypatch.setenv("GISIM", str(tmp_path / "missing"))
    with pytest.raises(gisim.BadInput, match="GISIM=.*missing: not an executable file"):
        gisim.find_gisim()
    monkeypatch.delenv("GISIM")
    # From the source tree, the build beside it; none there is an error naming where it looked.
    from gisim import _locate
    expected = os.path.join(os.path.dirname(os.path.dirname(_locate.PACKAGE_DIR)), "build", "sim", "gisim")
    assert _locate.candidates() == [("the source tree's build", expected)]
    monkeypatch.setattr(_locate, "_ROOT", str(tmp_path))
    with pytest.raises(gisim.BadInput, match=f"tried: .*{tmp_path}/build/sim/gisim"):
        gisim.find_gisim()
    # Installed: PREFIX/share/gisim/python runs PREFIX/bin/gisim.
    monkeypatch.setattr(_locate, "_ROOT", str(tmp_path / "share" / "gisim"))
    assert _locate.candidates() == [("installed beside the package", str(tmp_path / "bin" / "gisim"))]


def test_the_numpy_estimate_follows_the_rule_gisim_query_uses(tmp_path):
    # Photons on the plane y = 0 at x = 1..6, arriving downwards, one arriving upwards (behind).
    hits = some_hits(7)
    hits["position"] = [[x, 0, 0] for x in range(1, 7)] + [[0.5, 0, 0]]
    hits["incoming"][6] = [0, 1, 0]
    m = gisim.read_photon_map(write_map(tmp_path / "m.hits", hits, emitted=7))
    irradiance, radius, found = gisim.estimate_irradiance(m, [[0, 0, 0]], [0, 1, 0], k=3)
    # The behind photon is skipped; r_3 = 3; the two nearer ones' power over pi 3^2.
    assert radius.tolist() == [3.0] and found.tolist() == [3]
    assert np.allclose(irradiance[0], np.array([0.5, 0.25, 0.125]) * 2 / (np.pi * 9))
    with pytest.raises(gisim.BadInput, match="k >= 3"):
        gisim.estimate_irradiance(m, [[0, 0, 0]], [0, 1, 0], k=2)
