"""Result objects: save/load round trip, atomic writes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fjmanip import SimulationResult, simulate
from fjmanip.errors import ResultFileError, SignalNotFoundError
from fjmanip.io import atomic_write_bytes
from fjmanip.paper import paper_controller


def test_round_trip(tmp_path):
    r = simulate("paper_two_link", paper_controller("dsac"), duration=0.1)
    p = r.save(tmp_path / "run")
    assert p.suffix == ".npz" and [f.name for f in tmp_path.iterdir()] == ["run.npz"]
    back = SimulationResult.load(p)
    for k, v in r.signals.items():
        np.testing.assert_array_equal(back.signals[k], v)
    for k, v in r.controller_log.items():
        np.testing.assert_array_equal(back.controller_log[k], v)
    assert back.metadata["plant"]["name"] == "nominal"
    assert back.status == "ok"
    with np.load(p, allow_pickle=False) as z:  # readable without fjmanip
        header = json.loads(z["__metadata__"].item())
        assert header["format"] == 2 and header["metadata"]["plant"]["name"] == "nominal"
        np.testing.assert_array_equal(z["signal/q"], r.q)


def test_failed_write_leaves_no_file(tmp_path):
    target = tmp_path / "x.npz"
    target.write_bytes(b"old")

    def boom(fh):
        fh.write(b"partial")
        raise RuntimeError("crash mid-write")

    with pytest.raises(RuntimeError):
        atomic_write_bytes(target, boom)
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["x.npz"]


def test_missing_result(tmp_path):
    with pytest.raises(ResultFileError):
        SimulationResult.load(tmp_path / "nothing.npz")
    with pytest.raises(ResultFileError, match=r"looked for run\.npz, from '.*run'"):
        SimulationResult.load(tmp_path / "run")  # the path tried is said, and what was given


def test_a_folder_is_not_a_result_and_the_message_names_what_it_holds(tmp_path):
    SimulationResult({"t": np.zeros(2)}).save(tmp_path / "result.npz")
    with pytest.raises(ResultFileError, match=r"a folder, not a result file.*result\.npz") as ei:
        SimulationResult.load(tmp_path)
    assert ei.value.path == str(tmp_path) and "folder" in ei.value.reason


def test_unknown_signal():
    r = SimulationResult({"t": np.zeros(1)})
    with pytest.raises(AttributeError):
        r.nope  # type: ignore[attr-defined]  # noqa: B018
    with pytest.raises(SignalNotFoundError, match="no signal 'q'; it has: t") as ei:
        r.q  # noqa: B018
    assert isinstance(ei.value, KeyError) and ei.value.available == ["t"]


def test_atomic_writes_get_an_ordinary_file_mode(tmp_path):
    import os

    from fjmanip.io import atomic_write_text

    p = tmp_path / "a.txt"
    atomic_write_text(p, "one")
    assert p.stat().st_mode & 0o777 == 0o644  # not mkstemp's private 0600
    os.chmod(p, 0o640)
    atomic_write_text(p, "two")  # a rewrite keeps the file's own mode
    assert p.stat().st_mode & 0o777 == 0o640 and p.read_text() == "two"


@pytest.fixture(scope="module")
def run():
    return simulate("paper_two_link", paper_controller("dsac"), duration=0.05)


def test_typed_properties_and_units(run):
    assert run.q.shape == (50, 2) and run.tau.shape == (50, 2) and run.t.shape == (50,)
    assert run.components("q") == ["joint1", "joint2"] and run.units("tau") == ["N·m"] * 2
    assert run.output_labels == ["x (m)", "y (m)"] and run.units("xdot") == ["m/s"] * 2
    with pytest.raises(SignalNotFoundError, match="K_e"):
        run.log("K_q")


def test_loading_fjmanip_0_1_two_file_results(tmp_path, run):
    p = tmp_path / "old.npz"
    arrays = {f"signal/{k}": v for k, v in run.signals.items()}
    np.savez_compressed(p, **arrays, **{f"log/{k}": v for k, v in run.controller_log.items()})
    with pytest.raises(ResultFileError, match=r"no metadata inside and no old\.json") as ei:
        SimulationResult.load(p)
    assert "0.1" in ei.value.reason
    meta = {"status": "ok", "diverged_at": None, "metadata": {"plant": {"name": "nominal"}}}
    p.with_suffix(".json").write_text(json.dumps(meta))
    back = SimulationResult.load(p)
    np.testing.assert_array_equal(back.q, run.q)
    assert back.metadata["plant"]["name"] == "nominal"
    p.with_suffix(".json").write_text("{not json")
    with pytest.raises(ResultFileError, match=r"old\.json is not valid"):
        SimulationResult.load(p)


@pytest.mark.parametrize("content", [b"", b"garbage, not a zip", "truncated"])
def test_broken_files_are_result_file_errors(tmp_path, run, content):
    p = tmp_path / "bad.npz"
    if content == "truncated":
        good = run.save(tmp_path / "good.npz").read_bytes()
        p.write_bytes(good[: len(good) // 2])
    else:
        p.write_bytes(content)
    with pytest.raises(ResultFileError, match=r"not a readable \.npz") as ei:
        SimulationResult.load(p)
    assert isinstance(ei.value, OSError) and "truncated" in ei.value.reason


def test_a_npz_that_is_not_a_result(tmp_path):
    p = tmp_path / "other.npz"
    np.savez(p, a=np.zeros(3))
    with pytest.raises(ResultFileError, match="not an fjmanip result"):
        SimulationResult.load(p)


def test_corrupt_embedded_metadata(tmp_path, run):
    p = tmp_path / "c.npz"
    np.savez(p, **{"signal/t": run.t, "__metadata__": np.array("{oops")})
    with pytest.raises(ResultFileError, match=r"c\.npz:__metadata__ is not valid"):
        SimulationResult.load(p)


def test_to_pandas_wide_and_tidy(run):
    pytest.importorskip("pandas")
    df = run.to_pandas()
    assert df.index.name == "t" and len(df) == len(run)
    np.testing.assert_array_equal(df[("q", "joint2")].to_numpy(), run.q[:, 1])
    assert df.attrs["units"][("tau", "joint1")] == "N·m"
    assert df.attrs["metadata"]["status"] == "ok"
    long = run.to_pandas(tidy=True)
    assert list(long.columns) == ["t", "signal", "component", "value", "unit"]
    sel = long[(long.signal == "x") & (long.component == "y")]
    np.testing.assert_array_equal(sel.value.to_numpy(), run.x[:, 1])
    assert set(sel.unit) == {"m"}


def test_to_xarray(run):
    pytest.importorskip("xarray")
    ds = run.to_xarray()
    assert ds["q"].dims == ("time", "q_component")
    assert list(ds["q_component"].values) == ["joint1", "joint2"]
    np.testing.assert_array_equal(ds["tau"].values, run.tau)
    assert ds["x"].attrs["units"] == ["m", "m"] and ds.attrs["status"] == "ok"
    assert json.loads(ds.attrs["metadata"])["plant"]["name"] == "nominal"


def test_to_control(run):
    pytest.importorskip("control")
    resp = run.to_control()
    np.testing.assert_array_equal(resp.time, run.t)
    np.testing.assert_array_equal(resp.outputs, run.y.T)
    np.testing.assert_array_equal(resp.inputs, run.tau.T)
    assert resp.states.shape == (8, len(run))


def test_plot_draws_every_component(run):
    figs = run.plot()
    assert len(figs) == 6  # path, components, torque, K_e, K_x, K_u
    comp = figs[1]
    assert [ax.get_ylabel() for ax in comp.axes] == ["x (m)", "y (m)"]
    assert any("commanded" in t.get_text() for t in comp.axes[0].get_legend().get_texts())


def test_missing_optional_dependency_says_how_to_install(run, monkeypatch):
    import sys

    from fjmanip.errors import OptionalDependencyError

    monkeypatch.setitem(sys.modules, "pandas", None)  # makes "import pandas" fail
    with pytest.raises(OptionalDependencyError, match=r"fjmanip\[data\]") as ei:
        run.to_pandas()
    assert isinstance(ei.value, ImportError) and ei.value.extra == "data"


def _rewritten(tmp_path, run, *, header=None, signals=None, nan_q=False, shuffle_t=False):
    """The run saved with its header or signals changed, as another tool might write it."""
    arrays = {f"signal/{k}": v for k, v in run.signals.items()}
    arrays.update({f"signal/{k}": v for k, v in (signals or {}).items()})
    if nan_q:
        arrays["signal/q"] = arrays["signal/q"].copy()
        arrays["signal/q"][10, 0] = np.nan
    if shuffle_t:
        arrays["signal/t"] = arrays["signal/t"].copy()[::-1]
    head = {"format": 2, "status": run.status, "diverged_at": run.diverged_at,
            "metadata": json.loads(json.dumps(run.metadata, default=str))}  # fmt: skip
    head.update(header or {})
    p = tmp_path / "edited.npz"
    np.savez(p, **arrays, __metadata__=np.array(json.dumps(head)))
    return p


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"header": {"format": 99}}, "format 99.*up to 2"),
        ({"header": {"metadata": [1, 2]}}, "metadata is a list"),
        ({"header": {"status": "great"}}, "status 'great'"),
        ({"header": {"diverged_at": "soon"}}, "diverged_at 'soon'"),
        ({"signals": {"q": np.zeros((7, 2))}}, r"signal/q has shape \(7, 2\)"),
        ({"signals": {"tau": np.zeros((50, 3))}}, "signals of one width differ"),
        ({"signals": {"ee_position": np.zeros((50, 2))}}, "ee_position has width 2"),
        ({"signals": {"x": np.array([["a", "b"]] * 50)}}, "dtype <U1"),
        ({"nan_q": True}, r"signal/q is not finite at t = .*status is ok"),
        ({"shuffle_t": True}, "signal/t does not increase at sample"),
    ],
    ids=[
        "format",
        "metadata",
        "status",
        "diverged_at",
        "length",
        "width",
        "fixed",
        "dtype",
        "nan",
        "time order",
    ],
)
def test_a_result_file_with_a_wrong_layout_is_refused_on_load(tmp_path, run, change, match):
    with pytest.raises(ResultFileError, match=match) as ei:
        SimulationResult.load(_rewritten(tmp_path, run, **change))
    assert ei.value.reason
    SimulationResult.load(_rewritten(tmp_path, run))  # the unchanged file loads
