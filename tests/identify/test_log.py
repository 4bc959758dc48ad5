"""Drive logs: the CSV a lab writes, read back, and every way it can be wrong."""

from __future__ import annotations

import numpy as np
import pytest

from fjmanip.errors import DimensionError, NonFiniteInputError, ParameterError
from fjmanip.identify import DriveLog, read_drive_log, write_drive_log


def _log(n=2, K=50, tauj=True):
    t = np.arange(K) * 1e-3
    rng = np.random.default_rng(0)
    q, qm, tau = (rng.normal(size=(K, n)) for _ in range(3))
    return DriveLog(t, tuple(f"j{i}" for i in range(n)), q, qm, tau,
                    rng.normal(size=(K, n)) if tauj else None, "test")  # fmt: skip


def test_a_log_round_trips_through_its_csv(tmp_path):
    log = _log()
    back = read_drive_log(write_drive_log(log, tmp_path / "log.csv"))
    assert back.joints == log.joints
    for k in ("t", "q", "qm", "tau", "tauj"):
        assert np.array_equal(getattr(back, k), getattr(log, k)), k
    no_sensor = read_drive_log(write_drive_log(_log(tauj=False), tmp_path / "b.csv"))
    assert no_sensor.tauj is None


def test_a_simulated_run_is_a_log(tmp_path):
    import fjmanip
    from fjmanip.paper import paper_controller

    res = fjmanip.simulate("paper_two_link", paper_controller("dsac"), plant="nominal",
                           duration=0.05)  # fmt: skip
    res.save(tmp_path / "r.npz")
    log = read_drive_log(tmp_path / "r.npz")
    assert log.joints == tuple(res.joint_names) and np.array_equal(log.tau, res.signal("tau"))


def _csv(tmp_path, head, rows):
    p = tmp_path / "bad.csv"
    p.write_text(",".join(head) + "\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    return p


@pytest.mark.parametrize(
    ("head", "rows", "error", "match"),
    [
        (["t", "q_a", "qm_a"], [[0, 1, 1]] * 12, ParameterError, "tau_a"),
        (["q_a", "t"], [[0, 1]] * 12, ParameterError, "'t' first"),
        (["t", "q_a", "qm_a", "tau_a"], [[i * 1e-3 if i != 5 else 0.0, 0, 0, 0]
                                          for i in range(12)], ParameterError, "increasing"),
        (["t", "q_a", "qm_a", "tau_a"], [[i * 1e-3 + (i > 6) * 5e-4, 0, 0, 0]
                                          for i in range(12)], ParameterError, "evenly"),
        (["t", "q_a", "qm_a", "tau_a"], [[i * 1e-3, 0, "nan" if i == 7 else 0, 0]
                                          for i in range(12)], NonFiniteInputError, "qm_a"),
        (["t", "q_a", "qm_a", "tau_a"], [[i * 1e-3, 0, "x", 0] for i in range(12)],
         ParameterError, "numbers"),
    ],
)  # fmt: skip
def test_a_bad_log_is_refused_naming_what_is_wrong(tmp_path, head, rows, error, match):
    with pytest.raises(error, match=match):
        read_drive_log(_csv(tmp_path, head, rows))


def test_a_log_of_other_joints_is_refused_naming_them():
    log = _log()
    with pytest.raises(ParameterError, match="j0, j1"):
        log.select(["j0", "elbow"])
    with pytest.raises(DimensionError):
        DriveLog(np.arange(20) * 1e-3, ("a",), np.zeros((19, 1)), np.zeros((20, 1)),
                 np.zeros((20, 1)))  # fmt: skip
    assert log.select(["j1", "j0"]).joints == ("j1", "j0")


def test_a_motor_side_log_is_turned_link_side():
    log = _log(n=2)
    motor = DriveLog(log.t, log.joints, log.q, log.qm * [100.0, 50.0], log.tau / [100.0, 50.0],
                     log.tauj, "motor side")  # fmt: skip
    back = motor.to_link_side([100.0, 50.0])
    assert np.allclose(back.qm, log.qm, rtol=1e-15) and np.allclose(back.tau, log.tau, rtol=1e-15)
    with pytest.raises(ParameterError, match="--gear-ratio"):
        motor.to_link_side(0.0)


def test_a_drive_log_over_the_row_limit_is_refused_before_it_is_parsed(tmp_path):
    """A 10⁷-row log would take gigabytes to parse: its size is read from the bytes first."""
    from fjmanip.errors import ParameterError
    from fjmanip.identify import read_drive_log

    path = tmp_path / "big.csv"
    rows = "\n".join(f"{k * 1e-3:.3f},0,0,0" for k in range(300))
    path.write_text("t,q_j1,qm_j1,tau_j1\n" + rows + "\n")
    with pytest.raises(ParameterError, match=r"more than 100 rows") as err:
        read_drive_log(path, max_rows=100)
    assert "big.csv" in str(err.value) and "decimate" in str(err.value)
    assert read_drive_log(path).t.size == 300


def test_a_drive_log_that_is_not_utf8_is_refused_naming_the_file(tmp_path):
    from fjmanip.errors import ParameterError
    from fjmanip.identify import read_drive_log

    path = tmp_path / "bytes.csv"
    path.write_bytes(b"t,q_j1,qm_j1,tau_j1\n0,0,0,\xff\n")
    with pytest.raises(ParameterError, match=r"bytes\.csv.*byte"):
        read_drive_log(path)


def test_a_real_loggers_stamps_are_split_at_gaps_and_resampled(rotflex, truth, rich, tmp_path):
    """Jitter of ±0.3 ms, 1 % of the samples missing, a 0.5 s gap: identified as two pieces."""
    from conftest import V_EPS, measured, run

    from fjmanip.identify import identify, read_drive_logs

    log = measured(run(rotflex, truth, rich, 20.0), seed=1)
    rng = np.random.default_rng(2)
    stamps = log.t + rng.uniform(-3e-4, 3e-4, log.t.size)
    stamps[0], stamps[-1] = log.t[0], log.t[-1]
    keep = (rng.random(log.t.size) > 0.01) & ~((log.t > 9.0) & (log.t < 9.5))

    def at(x):  # the signals at the jittered stamps (the run's 1 kHz samples, interpolated)
        return np.column_stack([np.interp(stamps[keep], log.t, x[:, j]) for j in range(x.shape[1])])

    real = tmp_path / "real.csv"
    header = "t,q_joint1,qm_joint1,tau_joint1"
    body = np.column_stack([stamps[keep], at(log.q), at(log.qm), at(log.tau)])
    np.savetxt(real, body, delimiter=",", header=header, comments="", fmt="%.10g")
    with pytest.raises(ParameterError, match="resample"):
        read_drive_log(real)
    pieces = read_drive_logs(real)
    assert len(pieces) == 2 and pieces[0].source.endswith("#0")
    fit = identify(pieces, rotflex, ("damping", "friction", "motor_friction"), cutoff=10.0,
                   v_eps=V_EPS)  # fmt: skip
    j = fit.joints[0]
    assert abs(j.values["stiffness"] - 1.61) < 0.02 * 1.61
    assert abs(j.values["rotor_inertia"] - 0.0021) < 0.02 * 0.0021


def test_a_torque_sensor_column_for_one_joint_only_is_refused_naming_the_others(tmp_path):
    path = tmp_path / "partial.csv"
    rows = "\n".join(f"{k * 1e-3:.3f},0,0,0,0,0,0,0" for k in range(20))
    path.write_text("t,q_a,qm_a,tau_a,tauj_a,q_b,qm_b,tau_b\n" + rows + "\n")
    with pytest.raises(ParameterError, match=r"tauj_b.*every joint, or for none"):
        read_drive_log(path)
