"""The Python package (issue 19): the same files, messages and results as the CLI.

Run by .ci/run on the extension module that `cargo test --release --locked --workspace` built,
staged on PYTHONPATH; after `pip install ./python` (or `maturin develop`) the same tests run with
    python3 -m pytest python/tests -q
"""
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import hydronet

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
STRUT = os.path.join(ROOT, "networks", "dyno_strut.yaml")
REC = os.path.join(ROOT, "recordings", "independent", "strut_viscous_2k.csv")
CLI = os.environ.get("HYDRONET_CLI", os.path.join(ROOT, "target", "release", "hydronet"))


def test_validate_names_the_kind_and_counts():
    s = hydronet.validate(STRUT)
    assert s["kind"] == "circuit" and s["cylinders"] == 1 and s["nodes"] >= 3
    v = hydronet.validate(os.path.join(ROOT, "vehicles", "ginaf_dakar_2008.yaml"))
    # the two front corners (one file, mirrored) and the cross-linked rear
    assert v["kind"] == "vehicle" and v["circuits"] == ["ginaf_front_corner", "ginaf_front_corner", "ginaf_rear_axle"]


def test_a_bad_file_raises_with_file_line_and_column(tmp_path):
    bad = tmp_path / "bad.yaml"
    # a volume given in bar: the wrong dimension
    text = open(STRUT).read().replace("oil_volume: 0.6 L", "oil_volume: 0.6 bar", 1)
    assert "0.6 bar" in text
    bad.write_text(text)
    with pytest.raises(hydronet.HydronetError) as e:
        hydronet.validate(bad)
    msg = str(e.value)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "0.6 bar" in l)
    col = text.splitlines()[line - 1].index("0.6 bar") + 1
    # file:line:column of the bad value, and what is wrong
    assert f"{bad}:{line}:{col}" in msg, msg
    assert "bar" in msg and "volume" in msg.lower(), msg
    assert isinstance(e.value, ValueError)


def test_simulate_matches_the_cli_bit_for_bit(tmp_path):
    out = tmp_path / "cli.mf4"
    subprocess.run([CLI, "simulate", STRUT, "--inputs", REC, "-o", str(out)], check=True, capture_output=True)
    cli = hydronet.read_recording(out)
    rec = hydronet.simulate(STRUT, inputs=REC)
    assert rec.names == cli.names and len(rec) == len(cli) > 1000
    assert np.array_equal(rec.time, cli.time)
    for n in rec.names:
        assert np.array_equal(rec[n], cli[n]), n
        assert rec.units[n] == cli.units[n]
    # the unit view is the CSV's
    assert rec.units["piston.p"] == "bar"
    assert np.allclose(rec.in_unit("piston.p"), rec["piston.p"] / 1e5, rtol=1e-15)


def test_arrays_in_give_the_run_the_file_gives():
    from_file = hydronet.simulate(STRUT, inputs=REC)
    inputs = hydronet.read_recording(REC)
    cols = {"time [s]": inputs.time}
    for n in inputs.names:
        cols[f"{n} [{inputs.units[n]}]"] = inputs.in_unit(n)
    from_arrays = hydronet.simulate(STRUT, inputs=cols)
    for n in from_file.names:
        # the recording's values pass through their unit and back: within a rounding
        assert np.allclose(from_arrays[n], from_file[n], rtol=1e-9, atol=1e-9 * np.abs(from_file[n]).max()), n


def test_signals_and_bad_arguments():
    rec = hydronet.simulate(STRUT, signals=["sine:20mm:2Hz"], duration=0.5, dt=0.002)
    assert len(rec) == 251 and abs(rec.time[-1] - 0.5) < 1e-12
    x = rec["strut.x"]
    assert abs(x.max() - 0.020) < 1e-4, x.max()
    with pytest.raises(hydronet.HydronetError, match="duration and dt must be positive"):
        hydronet.simulate(STRUT, signals=["still"], duration=-1.0)
    with pytest.raises(hydronet.HydronetError, match="first column must be the time"):
        hydronet.simulate(STRUT, inputs={"strut.x [mm]": [0.0, 1.0]})


def test_dataframe_headed_as_the_csv():
    pd = pytest.importorskip("pandas")
    rec = hydronet.simulate(STRUT, signals=["sine:10mm:1Hz"], duration=0.2, dt=0.01)
    df = rec.to_dataframe()
    assert isinstance(df, pd.DataFrame) and df.index.name == "time [s]"
    assert "piston.p [bar]" in df.columns and len(df) == 21
    assert np.array_equal(df["piston.p [bar]"].to_numpy(), rec.in_unit("piston.p"))


def test_mdf4_written_from_python_reads_back(tmp_path):
    rec = hydronet.simulate(STRUT, signals=["sine:10mm:1Hz"], duration=0.2, dt=0.01)
    p = tmp_path / "r.mf4"
    hydronet.write_recording(p, rec)
    back = hydronet.read_recording(p)
    assert back.names == rec.names
    for n in rec.names:
        assert np.allclose(back[n], rec[n], rtol=1e-14, atol=0), n


def test_solve_is_the_cli_json():
    s = hydronet.solve(STRUT)
    cli = subprocess.run([CLI, "solve", STRUT, "--json"], check=True, capture_output=True, text=True).stdout
    import json

    want = json.loads(cli)
    assert s["nodes"] == want["nodes"]


def test_diagnose_finds_the_hidden_effect():
    r = hydronet.diagnose(os.path.join(ROOT, "experiments", "independent", "strut_viscous_2k.yaml"))
    first = r["effects"][0]
    assert first["effect"] == "viscous_friction", first
    fitted = [p for p in first["parameters"] if p["name"].endswith("viscous_damping")][0]["value"]
    assert abs(fitted / 2000.0 - 1) < 0.05, fitted


def test_runs_release_the_gil():
    # while a simulation runs in a thread, this thread keeps running Python
    done = threading.Event()
    result = {}

    def work():
        result["rec"] = hydronet.simulate(STRUT, inputs=REC)
        done.set()

    t = threading.Thread(target=work)
    count = 0
    t.start()
    t0 = time.perf_counter()
    while not done.is_set():
        count += 1
    t.join()
    assert len(result["rec"]) > 1000
    # with the GIL held for the whole run this loop would get a handful of turns at best
    assert count > 10_000, (count, time.perf_counter() - t0)


VEHICLE = os.path.join(ROOT, "vehicles", "ginaf_dakar_2008.yaml")
RAMP = os.path.join(ROOT, "roads", "ramp.yaml")
PARAMS = ["friction_force=0N,2kN", "tyre_stiffness=600kN/m,900kN/m"]


def cli_sweep(tmp_path):
    import csv

    out = tmp_path / "cli"
    subprocess.run(
        [CLI, "sweep", VEHICLE, "--road", RAMP, *sum((["--param", p] for p in PARAMS), []), "--duration", "2s", "-o", str(out)],
        check=True,
        capture_output=True,
    )
    with open(out / "sweep.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_sweep_on_a_dask_local_cluster_is_the_cli_sweep(tmp_path):
    distributed = pytest.importorskip("distributed")
    want = cli_sweep(tmp_path)
    assert len(want) == 4
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            # the runs go to two worker processes, not this one
            pids = set(client.run(os.getpid).values())
            assert len(pids) == 2 and os.getpid() not in pids
            rows = hydronet.sweep(
                VEHICLE, RAMP, PARAMS, duration="2 s", map=lambda f, *a: client.gather(client.map(f, *a))
            )
    assert rows == want


def test_sweep_in_process_and_its_errors():
    runs = hydronet.sweep_runs(VEHICLE, PARAMS)
    assert runs[1] == [("friction_force", "0N"), ("tyre_stiffness", "900kN/m")]
    with pytest.raises(hydronet.HydronetError, match="run 9"):
        hydronet.sweep_run(VEHICLE, RAMP, PARAMS, 9, "2 s")
    with pytest.raises(hydronet.HydronetError):
        hydronet.sweep_runs(VEHICLE, ["friction_force=2 bar"])


def test_the_chapter6_notebook_runs_and_shows_the_snubbing(tmp_path, monkeypatch):
    """examples/python/chapter6_study.py, shortened to the ramp and its landing (1.5 s)."""
    import importlib.util

    monkeypatch.setenv("HYDRONET_STUDY_DURATION", "1.5 s")
    spec = importlib.util.spec_from_file_location("chapter6_study", os.path.join(ROOT, "examples", "python", "chapter6_study.py"))
    study = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study)
    lines = {l["section"]: l for l in study.table(study.study())}
    assert len(lines) == len(study.SECTIONS)
    peak = lambda s, axle, which: float(lines[s][f"{axle}.peak_compression [-] {which}"])
    # 6.2: snubbing lowers the spike at the maximum (the fidelity table: front 0.560 -> 0.507)
    snub = "6.2 position-dependent damping"
    assert peak(snub, "front", "varied") < peak(snub, "front", "baseline") - 0.03
    # 6.6: the free fuel changes nothing visible
    fuel = "6.6 fuel free on its spring"
    assert abs(peak(fuel, "front", "varied") - peak(fuel, "front", "baseline")) < 1e-3
    # every section's baseline is the same run
    assert len({l["front.peak_compression [-] baseline"] for l in lines.values()}) == 1
