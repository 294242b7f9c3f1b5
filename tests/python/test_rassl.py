"""`import rassl` (python/): every file format read and written, a scenario
simulated into numpy arrays and dicts, the localizer frame by frame, the
direction finder on a numpy recording. Run by ctest with PYTHONPATH set to
the build's python/ folder (tests/python/CMakeLists.txt)."""
import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import rassl

SCENES = pathlib.Path(os.environ.get("RASSL_SOURCE_DIR", ".")) / "scenes"
TINY = SCENES / "classroom" / "tiny.toml"


def assert_close(a, b, path="record"):
    """Records equal up to the readers' normalisation of unit vectors."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), path
        for key in a:
            assert_close(a[key], b[key], f"{path}.{key}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert a == pytest.approx(b, rel=1e-12, abs=1e-15), path
    else:
        assert a == b, path


@pytest.fixture(scope="module")
def world():
    return rassl.simulate(str(TINY), seed=1)


def test_simulate_gives_records_a_map_and_a_recording(world):
    assert len(world["observations"]) == len(world["truth"]) > 0
    frame = world["observations"][0]
    assert frame["schema"] == "rassl.observation/1"
    assert frame["frame"] == 0 and frame["signals"]
    assert abs(np.linalg.norm(frame["signals"][0]["direction"]) - 1.0) < 1e-9
    assert world["truth"][0]["paths"][0]["order"] == 0
    assert len(world["map"]) > 1000 and world["map"].resolution > 0
    recording = world["recording"]
    assert recording.dtype == np.float32 and recording.flags["C_CONTIGUOUS"]
    assert recording.shape[0] == len(world["array"]["microphones"]) == 8
    assert np.isfinite(recording).all() and np.abs(recording).max() > 0
    # The same seed, the same world.
    again = rassl.simulate(str(TINY), seed=1)
    assert again["observations"] == world["observations"]
    assert np.array_equal(again["recording"], recording)


def test_the_localizer_gives_what_rassl_localize_gives(world, tmp_path):
    """Frame by frame from Python, the same estimates as the command on the
    same map and observations with the same seed (its defaults included)."""
    localizer = rassl.Localizer(world["map"], seed=3)
    from_python = [localizer.process(frame) for frame in world["observations"]]
    for estimate, frame in zip(from_python, world["observations"]):
        assert estimate["schema"] == "rassl.estimate/1" and estimate["frame"] == frame["frame"]
    rassl.write_map(world["map"], tmp_path / "map.bt")
    rassl.write_observations(tmp_path / "obs.jsonl", world["observations"])
    subprocess.run([os.environ["RASSL_BINARY"], "localize", "--map", str(tmp_path / "map.bt"),
                    "--observations", str(tmp_path / "obs.jsonl"), "--out",
                    str(tmp_path / "est.jsonl"), "--seed", "3"], check=True, capture_output=True)
    from_command = rassl.read_estimates(tmp_path / "est.jsonl")
    assert len(from_command) == len(from_python)
    for a, b in zip(from_python, from_command):
        assert a["status"] == b["status"]
        assert a["position"] == pytest.approx(b["position"], abs=1e-9)
        assert np.allclose(a["covariance"], b["covariance"], rtol=0, atol=1e-9)


def test_the_localizers_edge_branches_are_the_commands(world, tmp_path):
    """edge_branches=0 (the paper's single path per signal) gives what
    `rassl localize --edge-branches 0` gives; a count out of range is refused."""
    localizer = rassl.Localizer(world["map"], seed=3, edge_branches=0)
    from_python = [localizer.process(frame) for frame in world["observations"]]
    rassl.write_map(world["map"], tmp_path / "map.bt")
    rassl.write_observations(tmp_path / "obs.jsonl", world["observations"])
    subprocess.run([os.environ["RASSL_BINARY"], "localize", "--map", str(tmp_path / "map.bt"),
                    "--observations", str(tmp_path / "obs.jsonl"), "--out",
                    str(tmp_path / "est.jsonl"), "--seed", "3", "--edge-branches", "0"],
                   check=True, capture_output=True)
    from_command = rassl.read_estimates(tmp_path / "est.jsonl")
    assert len(from_command) == len(from_python)
    for a, b in zip(from_python, from_command):
        assert a["status"] == b["status"]
        assert a["position"] == pytest.approx(b["position"], abs=1e-9)
    with pytest.raises(rassl.Error, match="max_edge_branches"):
        rassl.Localizer(world["map"], edge_branches=17)


def test_the_localizer_refuses_a_bad_frame(world):
    localizer = rassl.Localizer(world["map"])
    bad = dict(world["observations"][0])
    bad["signals"] = [{"direction": [0, 0, 0], "energy": 1.0, "frequency": 1000.0}]
    with pytest.raises(rassl.Error, match="direction"):
        localizer.process(bad)
    with pytest.raises(rassl.Error):
        rassl.Localizer(world["map"], particles=0)


def test_doa_on_a_numpy_recording_finds_the_direct_sound(world):
    frames = rassl.doa(world["recording"], world["array"], frame_rate=4.0)
    assert len(frames) == len(world["truth"])
    truth = world["truth"][0]["paths"][0]["direction"]
    found = frames[0]["signals"]
    assert found
    best = max(np.dot(s["direction"], truth) for s in found)
    assert math.degrees(math.acos(min(1.0, best))) < 10.0


def test_doa_takes_the_activity_options_and_refuses_bad_ones(world):
    # The rise rule hears at least the frames the floor rule hears.
    plain = rassl.doa(world["recording"], world["array"], frame_rate=4.0)
    rising = rassl.doa(world["recording"], world["array"], frame_rate=4.0,
                       activity_rise_db=2.5)
    assert len(rising) == len(plain)
    assert sum(bool(f["signals"]) for f in rising) >= sum(bool(f["signals"]) for f in plain)
    for bad in [{"activity_rise_db": -1.0}, {"activity_rise_db": float("nan")},
                {"activity_db": 1e300}]:
        with pytest.raises(rassl.Error, match="out of range"):
            rassl.doa(world["recording"], world["array"], frame_rate=4.0, **bad)


def test_every_format_round_trips(world, tmp_path):
    rassl.write_observations(tmp_path / "o.jsonl", world["observations"])
    assert_close(rassl.read_observations(tmp_path / "o.jsonl"), world["observations"])
    rassl.write_truth(tmp_path / "t.jsonl", world["truth"])
    assert_close(rassl.read_truth(tmp_path / "t.jsonl"), world["truth"])
    localizer = rassl.Localizer(world["map"], seed=1)
    estimates = [localizer.process(f) for f in world["observations"]]
    rassl.write_estimates(tmp_path / "e.jsonl", estimates)
    assert_close(rassl.read_estimates(tmp_path / "e.jsonl"), estimates)
    rassl.write_map(world["map"], tmp_path / "m.bt")
    again = rassl.read_map(tmp_path / "m.bt")
    assert len(again) == len(world["map"])
    assert np.allclose(np.sort(again.centers(), axis=0), np.sort(world["map"].centers(), axis=0))
    rassl.write_array(tmp_path / "a.json", world["array"])
    array = rassl.read_array(tmp_path / "a.json")
    assert np.allclose(array["microphones"], world["array"]["microphones"])
    rassl.write_wav(tmp_path / "r.wav", world["recording"], world["sample_rate"])
    samples, rate = rassl.read_wav(tmp_path / "r.wav")
    assert rate == world["sample_rate"] and np.array_equal(samples, world["recording"])
    poses = rassl.read_poses(tmp_path / "o.jsonl")
    assert len(poses) == len(world["observations"])
    assert poses[0]["array"]["position"] == world["observations"][0]["array"]["position"]


def test_bad_records_are_refused_naming_the_record(tmp_path):
    with pytest.raises(rassl.Error, match="record"):
        rassl.write_observations(tmp_path / "o.jsonl", [{"schema": "rassl.observation/1"}])
    assert not (tmp_path / "o.jsonl").exists()
    with pytest.raises(rassl.Error):
        rassl.read_observations(tmp_path / "missing.jsonl")
    with pytest.raises(rassl.Error, match="2-D"):
        rassl.write_wav(tmp_path / "r.wav", np.zeros(10, dtype=np.float32), 16000.0)
