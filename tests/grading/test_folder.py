"""The read-only copy of a submission: regular files only, links and devices refused, capped."""

from __future__ import annotations

import os
import socket
import stat

import pytest

from bellman.grading.folder import copy_folder


@pytest.fixture
def src(tmp_path):
    folder = tmp_path / "src"
    (folder / "data" / "deep").mkdir(parents=True)
    (folder / "answers.json").write_text("{}")
    (folder / "policy.py").write_text("def act(o):\n    return 0\n")
    (folder / "data" / "deep" / "table.bin").write_bytes(bytes(range(256)) * 4)
    (folder / "__pycache__").mkdir()
    (folder / "__pycache__" / "x.pyc").write_bytes(b"\0")
    return folder


def files(root):
    return sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.is_file())


def test_a_copy_holds_the_same_bytes_read_only(src, tmp_path):
    made = copy_folder(src, tmp_path / "dst", max_bytes=1 << 20)
    assert made.refused == [] and made.incomplete is None
    assert files(made.folder) == ["answers.json", "data/deep/table.bin", "policy.py"]
    for name in files(made.folder):
        assert (made.folder / name).read_bytes() == (src / name).read_bytes()
        assert stat.S_IMODE((made.folder / name).stat().st_mode) == 0o444
    for d in (made.folder, made.folder / "data"):
        assert stat.S_IMODE(d.stat().st_mode) == 0o555


def test_links_special_files_and_hard_links_are_refused_unopened(src, tmp_path):
    os.symlink("/dev/zero", src / "zero")
    os.symlink("/etc", src / "etc")
    os.mkfifo(src / "fifo")
    os.link(src / "policy.py", src / "alias.py")
    with socket.socket(socket.AF_UNIX) as sock:
        sock.bind(str(src / "sock"))
        made = copy_folder(src, tmp_path / "dst", max_bytes=1 << 20)
    assert sorted(made.refused) == [
        "alias.py is a hard link to another file: not copied",
        "etc is a symbolic link: not copied",
        "fifo is a FIFO: not copied",
        "policy.py is a hard link to another file: not copied",
        "sock is a socket: not copied",
        "zero is a symbolic link: not copied",
    ]
    assert files(made.folder) == ["answers.json", "data/deep/table.bin"]


@pytest.mark.skipif(os.geteuid() != 0, reason="making a device file needs root")
@pytest.mark.parametrize(
    "kind, device", [(stat.S_IFCHR, (1, 3)), (stat.S_IFBLK, (7, 0))], ids=["char", "block"]
)
def test_a_device_file_is_refused(kind, device, src, tmp_path):
    os.mknod(src / "dev", 0o600 | kind, os.makedev(*device))
    assert copy_folder(src, tmp_path / "dst", 1 << 20).refused == ["dev is a device: not copied"]


def test_a_copy_stops_at_its_size_files_and_depth_with_the_first_files_kept(src, tmp_path):
    (src / "big.bin").write_bytes(b"x" * 5000)
    made = copy_folder(src, tmp_path / "a", max_bytes=4000)
    assert made.incomplete == f"its files hold more than {4000 / 2**20:g} MB"
    assert {"answers.json", "policy.py"} <= set(files(made.folder))
    assert "big.bin" not in files(made.folder)
    kept = [name for name in files(src) if "__pycache__" not in name]
    total = sum((src / name).stat().st_size for name in kept)
    made = copy_folder(src, tmp_path / "exact", max_bytes=total)  # exactly the budget: copied
    assert made.incomplete is None and files(made.folder) == kept
    assert all((made.folder / name).read_bytes() == (src / name).read_bytes() for name in kept)
    assert "more than" in copy_folder(src, tmp_path / "over", max_bytes=total - 1).incomplete
    made = copy_folder(src, tmp_path / "b", max_bytes=1 << 20, max_files=2)
    assert made.incomplete == "it holds more than 2 files"
    assert files(made.folder) == ["answers.json", "policy.py"]
    made = copy_folder(src, tmp_path / "c", max_bytes=1 << 20, max_depth=1)
    assert made.refused == ["data/deep/ is nested deeper than 1 folders"]
    made = copy_folder(src, tmp_path / "d", max_bytes=1 << 20, max_depth=2)
    assert made.refused == [] and "data/deep/table.bin" in files(made.folder)


@pytest.mark.parametrize("swap", ["symlink", "fifo"])
def test_a_file_replaced_after_it_was_listed_is_refused_unfollowed(
    swap, src, tmp_path, monkeypatch
):
    """A student's process racing the copy: ``policy.py`` becomes a link or a FIFO in between."""
    real_open, secret = os.open, tmp_path / "secret.txt"
    secret.write_text("the grader's")

    def swap_then_open(path, flags, *args):
        if str(path) == str(src / "policy.py") and (src / "policy.py").is_file():
            os.unlink(path)
            os.symlink(secret, path) if swap == "symlink" else os.mkfifo(path)
        return real_open(path, flags, *args)

    monkeypatch.setattr(os, "open", swap_then_open)  # opening the FIFO must not block
    made = copy_folder(src, tmp_path / "dst", max_bytes=1 << 20)
    assert files(made.folder) == ["answers.json", "data/deep/table.bin"]
    assert len(made.refused) == 1 and made.refused[0].startswith("policy.py ")


def test_a_folder_that_cannot_be_listed_is_named_and_the_rest_copied(src, tmp_path, monkeypatch):
    real_scandir, shut = os.scandir, {str(src / "data" / "deep"), str(tmp_path / "empty")}

    def scandir(path):
        if str(path) in shut:
            raise PermissionError(13, "Permission denied")
        return real_scandir(path)

    monkeypatch.setattr(os, "scandir", scandir)
    made = copy_folder(src, tmp_path / "dst", max_bytes=1 << 20)
    assert len(made.refused) == 1 and made.refused[0].startswith("data/deep/ ")
    assert "could not be listed (Permission denied)" in made.refused[0]
    assert files(made.folder) == ["answers.json", "policy.py"]
    (tmp_path / "empty").mkdir()
    made = copy_folder(tmp_path / "empty", tmp_path / "top", max_bytes=1 << 20)
    assert made.refused[0].startswith("the folder could not be listed")
