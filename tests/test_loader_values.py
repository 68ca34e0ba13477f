"""Numbers and files the strict loader must accept or refuse, each one a user once hit.

numpy scalars where a number goes, integers compared as integers, integers too large for a float,
a UTF-8 byte-order mark, devices, FIFOs and oversized files, deep nesting, and ``--set KEY=`` that
removes a key so that another applies.
"""

from __future__ import annotations

import os
import threading

import numpy as np
import pytest

import scarapid
from scarapid import ParameterError, config


@pytest.mark.parametrize("value", [np.int64(3), np.int32(3), np.float32(3.0), np.float64(3.0), np.uint8(3)])
def test_numpy_scalars_are_numbers(value):
    sc = scarapid.load_scenario("zhang", {"payload.mass_kg": value})
    assert sc.payload.mass_kg == 3.0 and type(sc.payload.mass_kg) is float


def test_numpy_bools_and_strings_are_not_numbers():
    for value in (np.bool_(True), True, "3", np.str_("3")):
        with pytest.raises(ParameterError, match=r"\[payload\] mass_kg must be a number"):
            scarapid.load_scenario("zhang", {"payload.mass_kg": value})


def test_integers_are_compared_as_integers():
    assert config.convert(int, 2**63 - 1, "seed") == 2**63 - 1  # float(2**63 - 1) would round it
    assert config.convert(int, np.uint64(2**64 - 1), "seed") == 2**64 - 1
    assert config.convert(int, 3.0, "n") == 3 and type(config.convert(int, 3.0, "n")) is int
    with pytest.raises(ParameterError, match="n must be an integer, got 2.5"):
        config.convert(int, 2.5, "n")
    with pytest.raises(ParameterError, match="n must be finite, got inf"):
        config.convert(int, float("inf"), "n")


def test_an_integer_too_large_for_a_float_is_not_finite():
    with pytest.raises(ParameterError, match=r"\[payload\] mass_kg must be finite, got an integer of 1329 bits"):
        scarapid.load_scenario("zhang", {"payload.mass_kg": 10**400})
    assert config.convert(float, 10**300, "x") == 1e300


def test_a_utf8_byte_order_mark_is_accepted(tmp_path):
    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbf" + b'[payload]\nkind = "constant"\nmass_kg = 2.0\n')
    assert config.read_toml(p) == {"payload": {"kind": "constant", "mass_kg": 2.0}}


def test_devices_fifos_and_oversized_files_are_refused_without_reading_them(tmp_path):
    with pytest.raises(ParameterError, match="/dev/zero is not a regular file"):
        config.read_toml("/dev/zero")
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    done: list[BaseException] = []

    def read() -> None:
        try:
            config.read_toml(fifo)
        except BaseException as exc:  # noqa: BLE001 - handed to the test thread
            done.append(exc)

    t = threading.Thread(target=read, daemon=True)
    t.start()
    t.join(5.0)
    assert not t.is_alive(), "reading a FIFO waited for a writer"
    assert isinstance(done[0], ParameterError) and "not a regular file" in str(done[0])
    big = tmp_path / "big.toml"
    big.write_bytes(b"# " + b"x" * config.MAX_FILE_BYTES + b"\n")
    with pytest.raises(ParameterError, match="is larger than 1048576 bytes"):
        config.read_toml(big)
    with pytest.raises(ParameterError, match="is a directory"):
        config.read_toml(tmp_path)


def test_deep_nesting_is_a_parameter_error(tmp_path):
    p = tmp_path / "deep.toml"
    p.write_text("x = " + "[" * 100_000 + "]" * 100_000 + "\n")
    with pytest.raises(ParameterError, match="nests arrays or tables too deeply"):
        config.read_toml(p)
    with pytest.raises(ParameterError, match="nests arrays too deeply"):
        config.parse_assignment("reference.start_m=" + "[" * 100_000 + "]" * 100_000)


def test_set_with_an_empty_value_removes_the_key():
    key, value = config.parse_assignment("reference.t_b_s=", allow_remove=True)
    assert key == "reference.t_b_s" and value is config.REMOVE
    assert config.parse_assignment("reference.t_b_s=") == ("reference.t_b_s", "")  # the plain parser: a string
    doc = config.apply({"reference": {"t_b_s": 0.1, "t_f_s": 1.0}}, {"reference.t_b_s": config.REMOVE,
                                                                     "reference.speed_m_s": 0.5})
    assert doc == {"reference": {"t_f_s": 1.0, "speed_m_s": 0.5}}
    with pytest.raises(ParameterError, match="cannot remove one entry of a list"):
        config.parse_assignment("controller.KP[0]=", allow_remove=True)
    base = scarapid.load_scenario("zhang")
    sc = scarapid.load_scenario("zhang", {"reference.t_b_s": config.REMOVE, "reference.speed_m_s": 0.5})
    assert sc.reference.t_b_s is None and sc.reference.speed_m_s == 0.5 and base.reference.t_b_s is not None


def test_presets_are_read_as_resources_from_a_zipped_install(tmp_path, monkeypatch):
    import zipfile

    from scarapid.scenario import presets

    real = presets._files()
    archive = tmp_path / "site.zip"
    with zipfile.ZipFile(archive, "w") as z:
        for name, res in real.items():
            z.writestr(f"scarapid/scenario/presets/{name}.toml", res.read_bytes())
    folder = zipfile.Path(archive, "scarapid/scenario/presets/")
    zipped = {p.name[: -len(".toml")]: p for p in folder.iterdir()}
    assert not any(isinstance(p, os.PathLike) for p in zipped.values())  # not files: what a zipped install gives
    monkeypatch.setattr(presets, "_files", lambda: zipped)
    assert presets.names() == tuple(sorted(real))
    for name in real:
        assert presets.document(name) == config.read_toml(real[name])
