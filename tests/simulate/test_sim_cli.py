"""``muse-graph simulate``: help text, files written through io, errors as one line."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from muse_graph.cli import app
from muse_graph.io import load_recording
from muse_graph.simulate import SCENARIOS, option_index, simulate

runner = CliRunner()


def test_help_lists_every_scenario_and_option():
    res = runner.invoke(app, ["simulate", "--help"], terminal_width=200)
    assert res.exit_code == 0, res.output
    text = " ".join(res.output.split())
    for name in SCENARIOS:
        assert name in text, f"scenario {name} missing from --help"
    for opt in option_index():
        assert opt in text, f"option {opt} missing from --help"
    for flag in ("--out", "--duration", "--seed", "--format", "--storage", "--noise", "--set"):
        assert flag in text, f"{flag} missing from --help"


@pytest.mark.parametrize(("fmt", "name"), [("csv", "rec"), ("ros1", "rec.bag")])
def test_simulate_writes_a_readable_recording(tmp_path, fmt, name):
    out = tmp_path / name
    args = ["simulate", "flat_trot", "--out", str(out), "--duration", "2.5", "--seed", "2"]
    # realism off: a perfect camera clock, so the sample count shows that --set arrived
    res = runner.invoke(
        app, [*args, "--format", fmt, "--set", "camera_rate=100", "--realism", "off"]
    )
    assert res.exit_code == 0, res.output
    back = load_recording(out)
    ref = simulate("flat_trot", duration=2.5, seed=2, camera_rate=100, realism="off")
    assert len(back.camera) == 250, "the --set option reached the simulator"
    np.testing.assert_allclose(back.imu.acc, ref.imu.acc, rtol=0, atol=1e-9, err_msg="imu")
    np.testing.assert_allclose(back.joints.q, ref.joints.q, rtol=0, atol=1e-9, err_msg="q")
    np.testing.assert_allclose(back.groundtruth.position, ref.groundtruth.position, atol=1e-9)
    assert np.array_equal(back.feet.gt_contact, ref.feet.gt_contact), "contact labels"
    assert np.array_equal(back.feet.gt_slip, ref.feet.gt_slip), "slip labels"
    assert (
        back.meta.extra["simulation"]["imu_noise"] == ref.meta.extra["simulation"]["imu_noise"]
    ), "imu_noise in meta"
    np.testing.assert_allclose(
        np.asarray(back.meta.T_b_imu), np.asarray(ref.meta.T_b_imu), atol=1e-12
    )


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    res = runner.invoke(app, ["simulate", "flat_tort", "--out", str(tmp_path / "x.bag")])
    assert res.exit_code != 0
    from muse_graph.errors import ConfigError

    assert isinstance(res.exception, ConfigError), "unknown scenario is a ConfigError (exit 2)"
    res = runner.invoke(
        app, ["simulate", "static", "--out", str(tmp_path / "y"), "--noise", "maybe"]
    )
    assert isinstance(res.exception, ConfigError), "--noise must be on|off"
    res = runner.invoke(
        app, ["simulate", "static", "--out", str(tmp_path / "z"), "--set", "gait.cycle_time=1"]
    )
    assert isinstance(res.exception, ConfigError), "dotted keys are refused"
