"""gisim run and validate from Python on a tiny worst-case sweep (about a second): cells and frames
as DataFrames, the folder gisim names, shards, and gisim's errors as exceptions."""
import json
import os

import pytest

import gisim


def test_a_dict_scenario_runs_and_its_cells_and_frames_are_dataframes(in_tmp, tiny_worst_case):
    r = gisim.run(tiny_worst_case)
    assert r.folder == str(in_tmp / "results" / "runs" / "tiny_py")
    cells = r.cells
    assert len(cells) == 4
    assert cells[["machines", "photons"]].values.tolist() == [[1, 1000], [1, 2000], [2, 1000], [2, 2000]]
    assert (cells["clock"] == "simulated").all() and (cells["fps"] > 0).all()
    frames = r.frames
    assert len(frames) == 4 * 2 and sorted(set(frames["cell"])) == [0, 1, 2, 3]
    # Each cell's mean frame time is the mean of its frames' (cells.csv holds every digit).
    mean_ms = frames.groupby("cell")["frame_s"].mean() * 1000
    assert mean_ms.tolist() == pytest.approx(cells["mean_frame_ms"].tolist(), rel=1e-12)
    assert "cells" in r.table_names() and "scaling" in r.tables
    assert r.summary["scenario"] == "tiny_py" and not r.partial
    assert "Results: results/runs/tiny_py" in r.stdout
    # Any folder gisim wrote loads the same.
    assert gisim.load(r.folder).cells.equals(cells)
    with pytest.raises(gisim.BadInput, match="no photon map for cell 0; this run wrote none"):
        r.photon_map(0)


def test_a_scenario_file_runs_where_gisim_says(in_tmp, tiny_worst_case):
    (in_tmp / "scen").mkdir()
    doc = dict(tiny_worst_case, output="../elsewhere/tiny")
    (in_tmp / "scen" / "tiny.json").write_text(json.dumps(doc))
    assert gisim.output_folder("scen/tiny.json") == str(in_tmp / "elsewhere" / "tiny")
    assert gisim.output_folder("scen/tiny.json", shard=(2, 4)) == str(in_tmp / "elsewhere" / "tiny.shard-2-of-4")
    assert gisim.output_folder("scen/tiny.json", output="mine") == str(in_tmp / "mine")
    r = gisim.run("scen/tiny.json", shard="2/2")
    assert r.folder == str(in_tmp / "elsewhere" / "tiny.shard-2-of-2")
    assert os.path.isdir(r.folder) and len(r.frames) == 2 * 2  # cells 1 and 3 of 4


def test_a_shipped_scenario_is_found_in_the_data_folder(in_tmp):
    s = gisim.load_scenario("scenarios/analytic_point_plane.json")
    assert os.path.isabs(s["platform"]) and os.path.exists(s["scene"]) and os.path.exists(s["devices"]["slave"])
    assert "valid scenario \"analytic_point_plane\"" in gisim.validate(s)
    assert gisim.output_folder(s) == str(in_tmp / "results" / "runs" / "analytic_point_plane")


def test_bad_input_raises_with_what_gisim_said(in_tmp, tiny_worst_case):
    bad = dict(tiny_worst_case, cycle=dict(tiny_worst_case["cycle"], frames=0))
    with pytest.raises(gisim.BadInput, match=r"cycle\.frames") as e:
        gisim.run(bad)
    assert e.value.returncode == 2
    assert not os.path.exists(in_tmp / "results")
    with pytest.raises(gisim.BadInput, match="nowhere.json"):
        gisim.validate("nowhere.json")
    with pytest.raises(gisim.UsageError) as e:
        gisim.run(tiny_worst_case, backend="carrier-pigeon")
    assert e.value.returncode == 64
    with pytest.raises(gisim.BadInput, match="name: required"):
        gisim.run({"platform": "x.json"})


def test_version_names_the_libraries(tiny_worst_case):
    v = gisim.version()
    assert v["gisim"] and "SimGrid" in v and "commit" in v
