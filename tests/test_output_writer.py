"""The one output writer cannot destroy: mounts, symlinks, the working directory, concurrent and killed writers.

Each case is one the writer once got wrong: a tmpfs mounted inside ``--out`` was emptied, ``--out ../self``
from inside the directory renamed it away, and two writers of one directory lost each other's files.
"""

from __future__ import annotations

import json
import os
import random
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from scarapid import ParameterError
from scarapid._io import write_outputs


def snapshot(d: Path) -> dict[str, bytes]:
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def leftovers(*dirs: Path) -> list[str]:
    return sorted(str(p) for d in dirs for p in d.rglob("*") if ".scarapid-tmp-" in p.name)


def text(s: str):
    return lambda p: p.write_text(s)


def test_a_filesystem_mounted_inside_out_keeps_its_files(tmp_path, tmpfs):
    res = tmp_path / "res"
    disk = tmpfs(res / "disk")
    (disk / "data.txt").write_text("data")
    write_outputs(res, {"zhang.json": text("{}"), "zhang.png": text("png")})
    assert (disk / "data.txt").read_text() == "data" and os.path.ismount(disk)
    assert sorted(p.name for p in res.iterdir()) == ["disk", "zhang.json", "zhang.png"]
    assert leftovers(tmp_path) == []


def test_out_as_a_mount_point_works_as_a_plain_directory(tmp_path, tmpfs):
    res = tmpfs(tmp_path / "res")
    (res / "mine.txt").write_text("mine")
    write_outputs(res, {"a.json": text("1")})
    write_outputs(res, {"a.json": text("2")})
    assert snapshot(res) == {"a.json": b"2", "mine.txt": b"mine"} and os.path.ismount(res)


def test_a_mount_point_on_the_way_to_a_file_is_refused(tmp_path, tmpfs):
    res = tmp_path / "res"
    tmpfs(res / "sub")
    with pytest.raises(ParameterError, match="is a mount point"):
        write_outputs(res, {"sub/a.json": text("1")})
    assert snapshot(res) == {} and leftovers(tmp_path) == []


def test_out_given_as_dotdot_self_and_as_dot_from_inside(tmp_path, monkeypatch):
    res = tmp_path / "results"
    res.mkdir()
    (res / "mine.txt").write_text("mine")
    monkeypatch.chdir(res)
    write_outputs("../results", {"a.json": text("1")})
    write_outputs(".", {"b.json": text("2")})
    assert Path.cwd() == res and res.is_dir()
    assert snapshot(res) == {"a.json": b"1", "b.json": b"2", "mine.txt": b"mine"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


def test_the_command_line_with_out_dotdot_self(tmp_path, monkeypatch, capsys):
    from scarapid.cli import main

    res = tmp_path / "results"
    res.mkdir()
    (res / "mine.txt").write_text("mine")
    monkeypatch.chdir(res)
    assert main(["run", "--preset", "zhang", "--out", "../results"]) == 0
    assert sorted(p.name for p in res.iterdir()) == ["mine.txt", "zhang.json", "zhang.png"]
    assert json.loads((res / "zhang.json").read_text())["metrics"]["e_tf_mm"] > 0
    capsys.readouterr()


def test_a_symlinked_out_writes_into_its_target(tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    (real / "mine.txt").write_text("mine")
    link = tmp_path / "link"
    link.symlink_to(real, target_is_directory=True)
    written = write_outputs(link, {"a.json": text("1")})
    assert link.is_symlink() and written == [link / "a.json"]
    assert snapshot(real) == {"a.json": b"1", "mine.txt": b"mine"}
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "new", target_is_directory=True)
    write_outputs(dangling, {"a.json": text("2")})
    assert dangling.is_symlink() and snapshot(tmp_path / "new") == {"a.json": b"2"}


def test_a_symlink_on_the_way_to_a_file_is_refused(tmp_path):
    res, elsewhere = tmp_path / "res", tmp_path / "elsewhere"
    res.mkdir()
    elsewhere.mkdir()
    (res / "sub").symlink_to(elsewhere, target_is_directory=True)
    with pytest.raises(ParameterError, match="is a symlink"):
        write_outputs(res, {"sub/a.json": text("1")})
    assert list(elsewhere.iterdir()) == []


def test_bad_file_names_are_refused_before_anything_is_written(tmp_path):
    for name in ("/abs.json", "../up.json", "a/../b.json", "", "a//b"):
        with pytest.raises(ParameterError, match="plain relative path"):
            write_outputs(tmp_path / "res", {"ok.json": text("1"), name: text("2")})
    assert list(tmp_path.iterdir()) == []


def test_a_directory_where_a_file_goes_is_refused(tmp_path):
    res = tmp_path / "res"
    (res / "a.json").mkdir(parents=True)
    (res / "a.json" / "keep.txt").write_text("keep")
    with pytest.raises(ParameterError, match="is a directory"):
        write_outputs(res, {"b.json": text("1"), "a.json": text("2")})
    assert snapshot(res) == {"a.json/keep.txt": b"keep"} and leftovers(res) == []


def test_new_directories_take_their_mode_from_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        write_outputs(tmp_path / "res", {"sub/a.json": text("1")})
    finally:
        os.umask(old)
    for d in (tmp_path / "res", tmp_path / "res" / "sub"):
        assert stat.S_IMODE(d.stat().st_mode) == 0o755, d


_WRITER = """
import sys
from scarapid._io import write_outputs
out, tag, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
payload = tag * 2000  # large enough that a torn file would show
for i in range(n):
    body = f"{tag}:{i}:" + payload
    write_outputs(out, {"a.txt": lambda p: p.write_text(body), "sub/b.txt": lambda p: p.write_text(body)})
print("done")
"""


@pytest.mark.outside_core
def test_four_concurrent_writers_of_one_directory_never_mix_or_lose(tmp_path):
    out = tmp_path / "res"
    procs = [subprocess.Popen([sys.executable, "-c", _WRITER, str(out), tag, "300"], stdout=subprocess.PIPE,
                              text=True) for tag in "wxyz"]
    for p in procs:
        stdout, _ = p.communicate(timeout=300)
        assert p.returncode == 0 and stdout.strip() == "done"
    files = snapshot(out)
    assert sorted(files) == ["a.txt", "sub/b.txt"]
    a = files["a.txt"].decode()
    tag, i, payload = a.split(":")
    assert tag in "wxyz" and payload == tag * 2000 and 0 <= int(i) < 300
    assert files["sub/b.txt"] == files["a.txt"]  # one writer's set, renamed under the lock
    assert leftovers(tmp_path) == [] and sorted(p.name for p in tmp_path.iterdir()) == ["res"]


@pytest.mark.outside_core
def test_writers_killed_at_random_moments_leave_whole_files_and_no_debris_after_the_next_run(tmp_path):
    rng = random.Random(20261221)
    out = tmp_path / "res"
    for k in range(12):
        if k % 4 == 0 and out.exists():  # sometimes the writer creates the directory, sometimes it exists
            for p in sorted(out.rglob("*"), reverse=True):
                p.rmdir() if p.is_dir() else p.unlink()
            out.rmdir()
        proc = subprocess.Popen([sys.executable, "-c", _WRITER, str(out), "k", "100000"], stdout=subprocess.DEVNULL)
        time.sleep(1.0 + rng.uniform(0.0, 0.4))  # after the interpreter's start, somewhere in the loop
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        if out.exists():
            for name, body in snapshot(out).items():
                if ".scarapid-tmp-" not in name:
                    tag, _, payload = body.decode().split(":")
                    assert tag == "k" and payload == "k" * 2000, name  # never a torn file
    write_outputs(out, {"a.txt": text("final"), "sub/b.txt": text("final")})
    assert snapshot(out) == {"a.txt": b"final", "sub/b.txt": b"final"}
    assert leftovers(tmp_path) == [] and sorted(p.name for p in tmp_path.iterdir()) == ["res"]
