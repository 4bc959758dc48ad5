"""``fjmanip frf``: the measured response of a known joint, its coherence and resonance."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import ENCODER, TORQUE_NOISE

import fjmanip
from fjmanip.cli import main
from fjmanip.identify import log_from_result, write_drive_log
from fjmanip.identify.frf import h1_estimate, resonance
from fjmanip.outputs import JointSpaceOutput

K, JM, JL = 1.61, 0.0021, 0.0059  # the Quanser card and the ROTFLEX link


@pytest.fixture(scope="module")
def broadband_log(rotflex, tmp_path_factory):
    """60 s under a motor PD with a random-phase multisine torque (0.1–20 Hz) added."""
    rng = np.random.default_rng(0)
    freqs = np.arange(0.1, 20.0, 0.1)  # a line every 0.1 Hz: the 10 s segments' bins
    phase = rng.uniform(0.0, 2 * np.pi, freqs.size)

    def law(t, m):
        shake = 0.003 * np.sum(np.sin(2 * np.pi * freqs * t + phase))
        return 0.5 * (0.0 - m.qm) + 0.02 * (0.0 - m.dqm) + shake

    plant = fjmanip.FlexibleJointPlant(rotflex, fjmanip.load_motor_layer("quanser_rotflex"))
    out = JointSpaceOutput(n=1)
    ideal = fjmanip.IdealModel.second_order(1, 10.0, 1.0, out.alpha)
    traj = fjmanip.PolylineTrajectory([np.zeros(1), np.full(1, 0.1)], durations=[60.0])
    res = fjmanip.simulate(plant, law, trajectory=traj, output=out, ideal_model=ideal,
                           duration=60.0)  # fmt: skip
    log = log_from_result(res, encoder_resolution=ENCODER, torque_noise=TORQUE_NOISE,
                          gear_ratio=70.0, seed=4)  # fmt: skip
    return write_drive_log(log, tmp_path_factory.mktemp("frf") / "broadband.csv")


def test_h1_recovers_a_known_filter_with_unit_coherence():
    rng = np.random.default_rng(1)
    u = rng.normal(size=40000)
    from scipy.signal import butter, freqz, lfilter

    b, a = butter(2, 0.1)
    y = lfilter(b, a, u)
    f, h, coh = h1_estimate(u, y, 1e-3, 2.0)
    _, true = freqz(b, a, worN=f, fs=1000.0)
    low = f < 100.0
    assert np.max(np.abs(h[low] - true[low])) < 0.02 and np.min(coh[low]) > 0.99


def test_the_resonance_of_a_known_joint_is_found_in_the_data_and_the_model(
    broadband_log, rotflex, tmp_path, capsys
):
    urdf = tmp_path / "rotflex.urdf"
    from fjmanip.robot.chain import planar_chain_urdf

    urdf.write_text(planar_chain_urdf([0.3], [3 * 0.0059 / 0.09], name="rotflex"))
    rc = main(["frf", str(broadband_log), "--robot", str(urdf), "--out", str(tmp_path / "o"),
               "--cutoff", "10", "--segment", "10"])  # fmt: skip
    printed = capsys.readouterr()
    assert rc == 0, printed.err
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    (joint,) = report["joints"]
    truth = np.sqrt(K * (1 / JM + 1 / JL)) / (2 * np.pi)  # free-free mode, 5.1 Hz
    print(joint, truth)
    resolution = 0.1  # 10 s segments
    assert abs(joint["resonance_data_hz"] - truth) <= resolution
    assert abs(joint["resonance_model_hz"] - joint["resonance_data_hz"]) <= resolution
    assert joint["model_modes_hz"][0] == pytest.approx(truth, rel=0.03)
    assert joint["coherent_band_hz"][0] < 1.0 and joint["coherent_band_hz"][1] > 15.0
    assert (tmp_path / "o" / "frf.png").exists() and (tmp_path / "o" / "frf.csv").exists()


def test_resonance_is_none_without_a_coherent_band():
    f = np.linspace(0.1, 10, 50)
    assert resonance(f, np.ones(50, complex), np.zeros(50, bool)) is None


def test_a_segment_longer_than_the_log_is_refused_naming_the_option():
    from fjmanip.errors import ParameterError

    with pytest.raises(ParameterError, match="--segment"):
        h1_estimate(np.zeros(100), np.zeros(100), 1e-3, 5.0)
