"""``trajectory.npz`` against ``summary.json`` and against MuJoCo: the documented fields, shapes and
rate; the COM path gives the summary's numbers; the scene rebuilds from the file alone."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import mujoco
import numpy as np
import pytest

from _outputs_helpers import ok, summary
from wallclimb.climbing.states import EndEffectorState
from wallclimb.errors import TrajectoryFileError
from wallclimb.outputs.trajectory import Trajectory, load_trajectory, rebuild_model

DURATION_S = 2.0


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("traj") / "run"
    ok("run", "--strategy", "crosswise", "--duration", DURATION_S, "--out", out, "--no-video")
    return out


@pytest.fixture(scope="module")
def traj(run_dir: Path) -> Trajectory:
    return load_trajectory(run_dir / "trajectory.npz")


def test_fields_shapes_and_dtypes(traj: Trajectory) -> None:
    n = traj.rows
    assert traj.qvel.shape == (n, 6 + 26)
    assert traj.qpos.shape == (n, 7 + 4 * 6 + 8)  # free joint, 6 balls (4 numbers), 8 hinges
    assert traj.com_m.shape == (n, 3) and traj.com_m.dtype == np.float64
    assert traj.state.shape == (n, 4) and traj.state.dtype == np.int8
    assert traj.holding.shape == (n, 4) and traj.holding.dtype == np.bool_
    assert traj.grip_point_m.shape == traj.effector_pos_m.shape == (n, 4, 3)
    assert traj.joint_torque_nm.shape == (n, 26) and traj.torque_limit_nm.shape == (26,)
    assert traj.effector_names == ("right_hand", "left_hand", "right_foot", "left_foot")
    assert traj.state_names == tuple(s.name.lower() for s in EndEffectorState)
    assert len(traj.joint_names) == 26


def test_time_span_and_rate(traj: Trajectory, run_dir: Path) -> None:
    s = summary(run_dir)
    assert traj.start_s == 0.0
    assert traj.end_s == pytest.approx(s["duration_s"], abs=1e-9)
    assert traj.end_s == pytest.approx(DURATION_S, abs=0.01)
    rate = traj.metadata["record_rate_hz"]
    assert rate >= 100.0
    assert np.median(np.diff(traj.time_s)) == pytest.approx(1.0 / rate, rel=1e-6)
    assert traj.rows == pytest.approx(DURATION_S * rate + 1, abs=1)


def test_com_path_gives_the_summarys_height_gain(traj: Trajectory, run_dir: Path) -> None:
    s = summary(run_dir)
    z = traj.com_m[:, 2]
    assert z[0] == pytest.approx(s["start_com_height_m"], abs=1e-9)
    assert z[-1] - z[0] == pytest.approx(s["height_gain_m"], abs=1e-9)
    # The file is sampled at 100 Hz; the summary's maximum is over every control tick.
    assert z.max() - z[0] == pytest.approx(s["max_height_gain_m"], abs=5e-3)
    assert z.max() - z[0] <= s["max_height_gain_m"] + 1e-12


def test_metadata_matches_the_summary(traj: Trajectory, run_dir: Path) -> None:
    s = summary(run_dir)
    m = traj.metadata
    for key in ("strategy", "height_m", "mass_kg", "wall_height_m", "timestep_s"):
        assert m[key] == s[key], key
    assert m["summary"] == s
    assert m["format_version"] == 1


def test_states_holding_grips_and_torques_agree(traj: Trajectory) -> None:
    st = np.asarray(traj.state)
    assert set(np.unique(st)) <= {int(s) for s in EndEffectorState}
    held = np.isin(st, [EndEffectorState.FIXED, EndEffectorState.MOVING])
    assert np.array_equal(held, np.asarray(traj.holding))
    assert np.isnan(traj.grip_point_m[~held]).all()
    assert np.isfinite(traj.grip_point_m[held]).all()
    gap = np.linalg.norm(traj.grip_point_m[held] - traj.effector_pos_m[held], axis=1)
    assert gap.max() < 0.03, "a holding effector is far from its grip point"
    assert (np.abs(traj.joint_torque_nm) <= traj.torque_limit_nm + 1e-6).all()
    assert (st == EndEffectorState.SWINGING).any(), "the run should contain a swing"


def test_scene_rebuilds_in_plain_mujoco_and_reproduces_the_com(traj: Trajectory, run_dir: Path) -> None:
    with np.load(run_dir / "trajectory.npz") as z:  # what docs/trajectory-format.md tells users to do
        model = mujoco.MjModel.from_xml_string(
            str(z["scene_xml"]), assets={"climber.xml": str(z["climber_xml"]).encode()}
        )
        qpos = z["qpos"]
        com = z["com_m"]
    data = mujoco.MjData(model)
    pelvis = model.body("pelvis").id
    for row in (0, len(qpos) // 2, len(qpos) - 1):
        data.qpos[:] = qpos[row]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        # com_m is MuJoCo's subtree_com of the step that produced qpos, i.e. from the positions one
        # physics step earlier (docs/trajectory-format.md): equal up to |v| * timestep.
        step = traj.metadata["timestep_s"]
        np.testing.assert_allclose(data.subtree_com[pelvis], com[row], atol=2.0 * step)
    assert float(model.body_subtreemass[pelvis]) == pytest.approx(traj.metadata["mass_kg"], rel=1e-6)


def test_scene_rebuilds_from_parameters_when_the_mjcf_is_absent(traj: Trajectory) -> None:
    from dataclasses import replace

    from_params = rebuild_model(replace(traj, scene_xml=None, climber_xml=None))
    stored = rebuild_model(traj)
    assert (from_params.nq, from_params.nv, from_params.nu) == (stored.nq, stored.nv, stored.nu)
    np.testing.assert_allclose(from_params.body_mass, stored.body_mass, rtol=1e-6)


def test_arrays_are_memory_mapped_and_compressed_copies_load(traj: Trajectory, tmp_path: Path) -> None:
    assert isinstance(traj.qpos, np.memmap)
    with np.load(traj.path) as z:
        arrays = {k: z[k] for k in z.files}
    copy = tmp_path / "copy.npz"
    np.savez_compressed(copy, **arrays)
    again = load_trajectory(copy)
    np.testing.assert_array_equal(again.qpos, traj.qpos)
    assert again.metadata == traj.metadata


def test_bad_files_raise_trajectory_file_error(traj: Trajectory, tmp_path: Path) -> None:
    with pytest.raises(TrajectoryFileError, match="no such file"):
        load_trajectory(tmp_path / "missing.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"\x00" * 100)
    with pytest.raises(TrajectoryFileError, match="not a readable"):
        load_trajectory(junk)
    with np.load(traj.path) as z:
        arrays = {k: z[k] for k in z.files}
    partial = tmp_path / "partial.npz"
    np.savez(partial, **{k: v for k, v in arrays.items() if k != "qpos"})
    with pytest.raises(TrajectoryFileError, match="missing qpos"):
        load_trajectory(partial)
    short = tmp_path / "short.npz"
    np.savez(short, **{**arrays, "com_m": arrays["com_m"][:-1]})
    with pytest.raises(TrajectoryFileError, match="com_m has"):
        load_trajectory(short)
    future = tmp_path / "future.npz"
    meta = json.loads(str(arrays["metadata"]))
    np.savez(future, **{**arrays, "metadata": np.array(json.dumps({**meta, "format_version": 99}))})
    with pytest.raises(TrajectoryFileError, match="format_version"):
        load_trajectory(future)
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(traj.path.read_bytes()[: traj.path.stat().st_size // 2])
    with pytest.raises(TrajectoryFileError):
        load_trajectory(truncated)
    assert zipfile.is_zipfile(traj.path)
