"""A physical run's photon map from Python: read into NumPy, agreeing with gisim's own counts, and
irradiance at points through gisim query, which the NumPy estimate matches (one cell, about 2 s)."""
import numpy as np
import pytest

import gisim


@pytest.fixture(scope="module")
def point_plane(tmp_path_factory):
    s = gisim.load_scenario("scenarios/analytic_point_plane.json")
    s["sweep"] = {"machines": [1], "photons": [10000]}
    s["outputs"] = {"photon_maps": True}
    return gisim.run(s, output=tmp_path_factory.mktemp("run") / "point_plane")


def test_the_photon_map_holds_what_the_cell_counted(point_plane):
    assert point_plane.photon_map_cells() == [0]
    m = point_plane.photon_map(0)
    cell = point_plane.table("physical_cells").iloc[0]
    assert len(m) == cell["hits_stored"] and m.emitted == cell["emitted"] == 10000
    # Each field where docs/photon_map_format.md puts it: direct light only, so every hit lies on the
    # floor y = 0, arrived downwards, was stored at its first surface, carries power, and the records are
    # sorted by photon id, each id below the photons emitted.
    assert np.allclose(m.position[:, 1], 0, atol=1e-5)
    assert (m.incoming[:, 1] < 0).all() and np.allclose(np.linalg.norm(m.incoming, axis=1), 1, atol=1e-5)
    assert (m.power > 0).all() and (m.bounce == 1).all()  # stored at the first interaction
    assert (np.diff(m.photon_id.astype(np.int64)) > 0).all() and m.photon_id.max() < m.emitted
    frame = point_plane.frames.iloc[-1]
    assert frame["budget.hits_stored"] == len(m)


def test_query_gives_the_irradiance_and_the_numpy_estimate_agrees(point_plane):
    m = point_plane.photon_map(0)
    points = np.array([[x, 0, z, 0, 1, 0] for x in (-0.5, 0, 0.5) for z in (-0.5, 0.5)])
    table = gisim.query(m, points, k=50)
    assert list(table.columns) == ["x", "y", "z", "nx", "ny", "nz", "irradiance_r", "irradiance_g", "irradiance_b",
                                   "radius", "found"]
    assert len(table) == 6 and (table["found"] == 50).all() and (table["irradiance_r"] > 0).all()
    irradiance, radius, found = gisim.estimate_irradiance(m, points[:, :3], [0, 1, 0], k=50)
    assert found.tolist() == table["found"].tolist()
    assert radius == pytest.approx(table["radius"].to_numpy(), rel=1e-5)
    assert irradiance[:, 0] == pytest.approx(table["irradiance_r"].to_numpy(), rel=1e-4)
    # The same points as (positions, normal) and as a fixed radius.
    again = gisim.query(point_plane.photon_map_path(0), (points[:, :3], [0, 1, 0]), radius=0.2)
    assert again["radius"].tolist() == pytest.approx([0.2] * 6, rel=1e-6)
    with pytest.raises(gisim.BadInput, match=r"shape \(2, 5\)"):
        gisim.query(m, np.zeros((2, 5)))
    with pytest.raises(gisim.BadInput, match="--k"):
        gisim.query(m, points, k=2)
