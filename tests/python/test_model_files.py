"""A model and its parameter file (issue 31): a named model is never replaced by the file's."""
import os
import pathlib

import pytest

import saunter

DATA = pathlib.Path(os.environ.get("SAUNTER_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2])) / "data/models"


def test_without_a_name_the_file_names_the_model():
    assert saunter.Model(params=DATA / "compass_gait.toml").name == "compass-gait"
    assert saunter.Model().name == "arc-foot"
    assert saunter.StepMap(params=DATA / "compass_gait.toml").model.name == "compass-gait"


def test_a_named_model_must_be_the_files():
    for call in (lambda: saunter.Model("arc-foot", params=DATA / "compass_gait.toml"),
                 lambda: saunter.StepMap("arc-foot", params=DATA / "compass_gait.toml"),
                 lambda: saunter.fixed_point(model="arc-foot", params=str(DATA / "compass_gait.toml"), slope=0.05)):
        with pytest.raises(ValueError, match="is for model 'compass-gait', not 'arc-foot'"):
            call()


def test_a_job_walks_the_files_model():
    # The compass gait's period-1 gait at 0.05 (the arc-foot walker's has theta1 near 0.4).
    r = saunter.fixed_point(params=str(DATA / "compass_gait.toml"), slope=0.05, guess="0.27,-1.08,-0.40")
    assert abs(r.gait.state[0] - 0.266821222369) < 1e-9
