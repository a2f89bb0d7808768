"""The kernel binding's layout check: every ctypes mirror against the C library's own offsetof / sizeof table."""

from __future__ import annotations

import ctypes

import pytest

from wallclimb.control import kernel


def test_every_mirror_matches_its_c_struct_field_by_field() -> None:
    table = kernel.c_layout(kernel.library())
    assert set(table) == set(kernel.MIRRORS)
    for c_name, mirror in kernel.MIRRORS.items():
        kernel.check_layout(mirror, table[c_name], c_name)  # raises on any difference
        fields = table[c_name]
        assert [name for name, _ in mirror._fields_] == sorted(
            (name for name in fields if name), key=lambda name: fields[name][0]
        )
        assert ctypes.sizeof(mirror) == fields[""][1]


def _mirror_with(fields: list[tuple[str, object]]) -> type[ctypes.Structure]:
    return type("Drifted", (ctypes.Structure,), {"_fields_": fields})


def test_two_swapped_fields_fail_the_check_naming_both() -> None:
    fields = list(kernel.Hot._fields_)
    i, j = [k for k, (name, _) in enumerate(fields) if name in ("touch_points", "touch_forces")]
    fields[i], fields[j] = fields[j], fields[i]  # same type and size: only the offsets tell
    table = kernel.c_layout(kernel.library())["wc_hot"]
    with pytest.raises(kernel.KernelLayoutError, match=r"touch_forces: offset.*touch_points: offset"):
        kernel.check_layout(_mirror_with(fields), table, "wc_hot")


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda f: [(n, ctypes.c_double if n == "ticks" else t) for n, t in f],  # same size: only the kind tells
            r"ticks: offset, size, kind \(.*, 'd'\), C \(.*, 'l'\)",
        ),
        (lambda f: [x for x in f if x[0] != "dt"], "dt: in the C struct, not in the mirror"),
        (lambda f: [*f, ("extra", ctypes.c_int)], "extra: not in the C struct"),
    ],
)
def test_a_changed_type_a_missing_field_or_an_extra_field_fails_the_check(change, message) -> None:  # type: ignore[no-untyped-def]
    table = kernel.c_layout(kernel.library())["wc_effort"]
    with pytest.raises(kernel.KernelLayoutError, match=message):
        kernel.check_layout(_mirror_with(change(list(kernel.EffortState._fields_))), table, "wc_effort")


def test_the_kernel_refuses_a_mujoco_other_than_the_one_its_headers_came_from(monkeypatch: pytest.MonkeyPatch) -> None:
    """The C reads mjModel / mjData through MuJoCo's headers: built with 4.2.0's, it must not run on another
    version's structs. The library reports the headers' version; loading under another MuJoCo is refused."""
    import mujoco

    built = int(kernel.library().wc_mujoco_version())
    assert built == mujoco.mj_version()  # the installed build: the headers of the MuJoCo that runs
    monkeypatch.setattr(mujoco, "mj_version", lambda: built + 1000)  # the next minor version
    major, minor = built // 1000000, built // 1000 % 1000
    expected = rf"built with MuJoCo {major}\.{minor}\.\d+'s headers but MuJoCo {major}\.{minor + 1}\.\d+ is installed"
    with pytest.raises(kernel.KernelLayoutError, match=expected):
        kernel._library()
