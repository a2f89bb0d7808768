"""``replay`` and ``export`` refuse a damaged or forged ``trajectory.npz`` with one line, exit 2.

The damaged files are made from a real run's file: bytes overwritten inside the archive (the zip's
own CRC-32 then disagrees, as ``zipfile`` itself reports), or arrays replaced and the archive
rewritten by ``numpy.savez`` (valid zip, nonsense content), or a zip directory that promises more
than a day-long run (a zip bomb). Nothing is written to ``--out``.
"""

from __future__ import annotations

import io
import struct
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from _outputs_helpers import ok
from test_cli_errors import assert_one_error_line, run_cli
from wallclimb.cli.main import EXIT_USAGE
from wallclimb.outputs.trajectory import load_trajectory


@pytest.fixture(scope="module")
def good(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("checks") / "run"
    ok("run", "--duration", "0.5", "--no-video", "--out", out)
    return out / "trajectory.npz"


def _arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def _resaved(good: Path, tmp: Path, change: Callable[[dict[str, np.ndarray]], None]) -> Path:
    arrays = _arrays(good)
    change(arrays)
    path = tmp / "bad.npz"
    np.savez(path, **arrays)  # type: ignore[arg-type]
    return path


def _set(name: str, value: Callable[[np.ndarray], np.ndarray]) -> Callable[[dict[str, np.ndarray]], None]:
    def change(arrays: dict[str, np.ndarray]) -> None:
        arrays[name] = value(arrays[name].copy())

    return change


def _poke(a: np.ndarray, index: tuple[int | slice, ...], value: float) -> np.ndarray:
    a[index] = value
    return a


MUTANTS: list[tuple[str, Callable[[dict[str, np.ndarray]], None], str]] = [
    ("time-scaled-1e10", _set("time_s", lambda t: t * 1e10), "time_s must be finite and increasing"),
    ("time-negative", _set("time_s", lambda t: t - 1.0), "time_s must be finite and increasing"),
    ("effector-names-0d", _set("effector_names", lambda a: np.array("right_hand")), "effector_names must be a 1-D"),
    (
        "effector-names-unknown",
        _set("effector_names", lambda a: np.array(["tail", *a[1:]])),
        "effector_names: unknown name 'tail'",
    ),
    ("joint-names-short", _set("joint_names", lambda a: a[:-1]), "joint_names: 25 names"),
    ("state-names-int", _set("state_names", lambda a: np.arange(5)), "state_names must be a 1-D array of strings"),
    ("qpos-1e300", _set("qpos", lambda q: _poke(q, (3, 10), 1e300)), "qpos holds a non-finite value or one beyond"),
    ("qpos-nan", _set("qpos", lambda q: _poke(q, (2, 20), np.nan)), "qpos holds a non-finite value"),
    ("qvel-inf", _set("qvel", lambda q: _poke(q, (1, 0), np.inf)), "qvel holds a non-finite value"),
    ("torque-nan", _set("joint_torque_nm", lambda q: _poke(q, (0, 5), np.nan)), "joint_torque_nm holds"),
    ("root-quaternion-zero", _set("qpos", lambda q: _poke(q, (slice(None), slice(3, 7)), 0.0)), "quaternion"),
    ("ball-quaternion-long", _set("qpos", lambda q: _poke(q, (4, 7), 2.0)), "qpos columns 7-10 hold a quaternion"),
    ("state-99", _set("state", lambda s: _poke(s, (5, 1), 99)), "state holds code 99; allowed: 0..4"),
    ("state-minus-7", _set("state", lambda s: _poke(s, (5, 1), -7)), "state holds code -7"),
    ("state-float", _set("state", lambda s: s.astype(np.float64)), "state has dtype float64, expected int8"),
    ("holding-int", _set("holding", lambda h: h.astype(np.int64)), "holding has dtype int64, expected bool"),
    ("qpos-float32", _set("qpos", lambda q: q.astype(np.float32)), "qpos has dtype float32"),
    ("grip-nan-while-holding", _set("grip_point_m", lambda g: g * np.nan), "grip_point_m must be a finite point"),
    ("rows-disagree", _set("qvel", lambda q: q[:-1]), "qvel has shape"),
    ("metadata-not-json", _set("metadata", lambda m: np.array("{not json")), "metadata is not valid JSON"),
]


@pytest.mark.parametrize(("change", "message"), [m[1:] for m in MUTANTS], ids=[m[0] for m in MUTANTS])
@pytest.mark.parametrize("command", ["replay", "export"])
def test_nonsense_content_is_refused(
    good: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    change: Callable[[dict[str, np.ndarray]], None],
    message: str,
    command: str,
) -> None:
    bad = _resaved(good, tmp_path, change)
    out = tmp_path / ("o.mp4" if command == "replay" else "o.bvh")
    code, _, err = run_cli([command, str(bad), "--out", str(out)], capsys)
    assert code == EXIT_USAGE, err
    assert_one_error_line(err, "bad.npz", message)
    assert not out.exists()


def _member_data_offset(path: Path, name: str) -> tuple[int, int]:
    with zipfile.ZipFile(path) as zf:
        info = zf.getinfo(name)
    with open(path, "rb") as f:
        f.seek(info.header_offset)
        local = f.read(30)
    start = info.header_offset + 30 + int.from_bytes(local[26:28], "little") + int.from_bytes(local[28:30], "little")
    return start, info.file_size


@pytest.mark.parametrize("command", ["replay", "export"])
def test_overwritten_bytes_fail_the_crc(
    good: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str
) -> None:
    """50 ``qpos`` values overwritten in place: valid-looking numbers, but the zip's CRC-32 disagrees."""
    bad = tmp_path / "bad.npz"
    data = bytearray(good.read_bytes())
    start, size = _member_data_offset(good, "qpos.npy")
    body = start + size - 50 * 8  # the last 50 values, after the .npy header
    data[body : body + 50 * 8] = np.full(50, 0.25).tobytes()
    bad.write_bytes(bytes(data))
    with pytest.raises(zipfile.BadZipFile, match="CRC"), zipfile.ZipFile(bad) as zf:  # zipfile's own check
        zf.read("qpos.npy")
    out = tmp_path / ("o.mp4" if command == "replay" else "o.bvh")
    code, _, err = run_cli([command, str(bad), "--out", str(out)], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, "qpos.npy: CRC-32 mismatch")
    assert not out.exists()


def test_truncated_file(good: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.npz"
    bad.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    code, _, err = run_cli(["export", str(bad), "--out", str(tmp_path / "o.bvh")], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, "bad.npz: not a readable .npz trajectory")


def _forged_bomb(good: Path, path: Path, rows: int) -> None:
    """A compressed qpos member whose header and zip directory promise ``rows`` rows (32-bit sizes).

    Only the header and a few bytes are really compressed in the member; its sizes in the local
    header and the central directory are rewritten to promise the whole array.
    """
    arrays = _arrays(good)
    header = np.lib.format.header_data_from_array_1_0(arrays["qpos"]) | {"shape": (rows, arrays["qpos"].shape[1])}
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, header)
    head = buf.getvalue()
    promised = len(head) + rows * arrays["qpos"].shape[1] * 8
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as zf:
        for name, a in arrays.items():
            if name != "qpos":
                with zf.open(f"{name}.npy", "w") as f:
                    np.lib.format.write_array(f, a, allow_pickle=False)
        zf.writestr(zipfile.ZipInfo("qpos.npy"), head + bytes(64), compress_type=zipfile.ZIP_DEFLATED)
    data = bytearray(path.read_bytes())
    # Rewrite the uncompressed size: local header (offset 22) and central directory entry (offset 24).
    for sig, off in ((b"PK\x03\x04", 22), (b"PK\x01\x02", 24)):
        pos = 0
        while (pos := data.find(sig, pos)) >= 0:
            name_field = 30 if sig == b"PK\x03\x04" else 46
            name_len = int.from_bytes(data[pos + (26 if sig == b"PK\x03\x04" else 28) :][:2], "little")
            if bytes(data[pos + name_field : pos + name_field + name_len]) == b"qpos.npy":
                data[pos + off : pos + off + 4] = struct.pack("<I", promised)
            pos += 4
    path.write_bytes(bytes(data))


@pytest.mark.parametrize(
    ("promised_bytes", "message"),
    [(3 << 30, "compressed members inflate to more than 2048 MiB"), (400 << 20, "qpos has shape")],
    ids=["3GiB", "400MB"],
)
def test_zip_bomb_is_refused_before_inflating(
    good: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], promised_bytes: int, message: str
) -> None:
    """A member promising gigabytes is refused from the directory and its header alone.

    The member really holds a header and 64 bytes: had the reader inflated it, it would have failed
    on the missing data (or, for a real bomb, filled the memory) instead of naming the size.
    """
    bad = tmp_path / "bad.npz"
    rows = promised_bytes // (39 * 8)
    _forged_bomb(good, bad, rows)
    with zipfile.ZipFile(bad) as zf:
        assert zf.getinfo("qpos.npy").file_size > promised_bytes - 400  # what zipfile sees: the promised size
    code, _, err = run_cli(["export", str(bad), "--out", str(tmp_path / "o.bvh")], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, "bad.npz", message)


def test_the_good_file_still_loads(good: Path) -> None:
    traj = load_trajectory(good)
    assert traj.rows == 51


def test_qpos_layout_is_mujocos() -> None:
    """The quaternion columns and sizes the checks use are those of MuJoCo's compiled scene."""
    import mujoco

    from wallclimb.model.builder import SceneSpec, build_scene
    from wallclimb.outputs.trajectory import qpos_layout

    model = build_scene(SceneSpec()).model
    free, ball = int(mujoco.mjtJoint.mjJNT_FREE), int(mujoco.mjtJoint.mjJNT_BALL)
    want = [
        int(model.jnt_qposadr[j]) + (3 if int(model.jnt_type[j]) == free else 0)
        for j in range(model.njnt)
        if int(model.jnt_type[j]) in (free, ball)
    ]
    columns, nq, nv = qpos_layout()
    assert list(columns) == want and (nq, nv) == (model.nq, model.nv)
