"""gisim.advise: the advice folder read back as an Advice, its chosen scenario run by gisim.run."""
import os

import pytest

import gisim


def test_advise_answers_and_its_chosen_scenario_runs_meeting_the_targets(in_tmp):
    scenario = os.path.join(gisim.data_dir(), "scenarios", "physical_cornell_gigabit.json")
    advice = gisim.advise(scenario, fps=150, max_error=0.17, output="advice", photons=[1000, 2000, 4000, 8000],
                          designs=["master_blocking", "image_space"], max_slaves=2, verify=2,
                          reference_photons=80000)
    assert isinstance(advice, gisim.Advice)
    assert isinstance(gisim.load("advice"), gisim.Advice)
    answer = advice.answer
    assert answer is not None, advice.stdout
    assert answer["photons"] in (1000, 2000, 4000, 8000)
    assert answer["verified_fps"] >= 150 and answer["verified_error"] <= 0.17
    assert set(advice.evaluated["photons"]) <= {1000, 2000, 4000, 8000}
    assert "points" in advice.accuracy and "density" not in advice.accuracy
    run = gisim.run(advice.chosen, output="chosen_run")
    assert 1000.0 / run.cells["mean_frame_ms"].iloc[0] >= 150
    if "accuracy" in advice.chosen:  # a design keeping the map on its slaves runs as advised, unmeasured
        assert advice.accuracy["points"] == advice.chosen["accuracy"]["points"]
        assert run.cells["rms_rel_error"].iloc[0] <= 0.17


def test_advise_refuses_a_bad_target_naming_the_option(in_tmp):
    scenario = os.path.join(gisim.data_dir(), "scenarios", "physical_cornell_gigabit.json")
    with pytest.raises(gisim.BadInput, match="--max-error"):
        gisim.advise(scenario, fps=30, max_error=1.5, output="advice")
    assert not os.path.exists("advice")
