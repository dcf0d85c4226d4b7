"""Safe output files (aeroelastic_jsbsim.outputs): regular files only, renamed when complete."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from aeroelastic_jsbsim.outputs import (
    OutputBusyError,
    OutputLock,
    OutputPathError,
    SafeOutput,
    check_distinct,
    check_output_path,
    partials_of,
    temp_path,
    written,
)


def test_commit_renames_only_when_complete(tmp_path):
    target = tmp_path / "a.csv"
    out = SafeOutput(target)
    out.write("x,y\n1,2\n")
    assert not target.exists() and len(partials_of(target)) == 1
    assert out.commit() == target
    assert target.read_text() == "x,y\n1,2\n" and not partials_of(target)
    assert sorted(q.name for q in tmp_path.iterdir()) == ["a.csv"]  # no lock left


def test_failure_keeps_partial_with_failed_line_and_no_target(tmp_path):
    target = tmp_path / "a.csv"
    with pytest.raises(RuntimeError), SafeOutput(target) as out:
        out.write("x\n1\n")
        raise RuntimeError("diverged at t = 3 s")
    assert not target.exists()
    (part,) = partials_of(target)
    assert part.read_text() == "x\n1\n# FAILED: diverged at t = 3 s\n"


@pytest.mark.parametrize("kind", ["directory", "fifo", "symlink", "device"])
def test_special_file_at_output_path_refused_and_untouched(tmp_path, kind):
    target = tmp_path / "out.csv"
    if kind == "directory":
        target.mkdir()
    elif kind == "fifo":
        os.mkfifo(target)
    elif kind == "symlink":
        (tmp_path / "real.csv").write_text("keep\n")
        target.symlink_to(tmp_path / "real.csv")
    else:
        target = "/dev/full"
        if not os.path.exists(target):
            pytest.skip("no /dev/full here")
    before = os.lstat(target)
    with pytest.raises(OutputPathError, match="-o/--output .*only regular files"):
        check_output_path(target)
    with pytest.raises(OutputPathError):
        SafeOutput(target)
    after = os.lstat(target)
    assert (after.st_mode, after.st_ino) == (before.st_mode, before.st_ino)
    if kind == "symlink":
        assert (tmp_path / "real.csv").read_text() == "keep\n"


def test_special_file_at_lock_path_refused(tmp_path):
    target = tmp_path / "out.csv"
    os.mkfifo(tmp_path / "out.csv.lock")
    with pytest.raises(OutputPathError, match="a FIFO"):
        SafeOutput(target)


def test_temporary_names_unique_to_each_write(tmp_path):
    names = {temp_path(tmp_path / "a.csv") for _ in range(100)}
    assert len(names) == 100 and all(str(os.getpid()) in n.name for n in names)


def test_second_writer_of_one_target_refused_naming_the_first(tmp_path):
    target = tmp_path / "same.csv"
    first = SafeOutput(target)
    first.write("a\n")
    code = (
        "import sys; from aeroelastic_jsbsim.outputs import SafeOutput, OutputBusyError\n"
        f"try:\n    SafeOutput({str(target)!r})\nexcept OutputBusyError as e:\n    print(e); sys.exit(3)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=os.environ)
    assert r.returncode == 3, r.stderr
    assert f"being written by another run (pid {os.getpid()})" in r.stdout
    first.commit()
    assert target.read_text() == "a\n"
    with SafeOutput(target) as again:  # released: the next run may write it
        again.write("b\n")
    assert target.read_text() == "b\n"


def test_lock_of_a_killed_writer_does_not_block(tmp_path):
    target = tmp_path / "k.csv"
    code = f"import aeroelastic_jsbsim.outputs as o; o.OutputLock({str(target)!r}); import os; os._exit(0)"

    subprocess.run([sys.executable, "-c", code], env=os.environ, check=False)
    assert (tmp_path / "k.csv.lock").exists()  # left behind, but no process holds it
    with OutputLock(target):
        pass
    with pytest.raises(OutputBusyError), OutputLock(target), OutputLock(target, what="batch"):
        pass


def test_output_never_an_input_nor_another_output(tmp_path):
    (tmp_path / "ac").mkdir()
    (tmp_path / "ac" / "ac.toml").write_text("x")
    (tmp_path / "m.npz").write_bytes(b"x")
    os.link(tmp_path / "m.npz", tmp_path / "hard.npz")
    (tmp_path / "sym.npz").symlink_to(tmp_path / "m.npz")
    for out in ("m.npz", "hard.npz", "sym.npz"):
        with pytest.raises(OutputPathError, match="an output never replaces an input"):
            check_distinct({"-o/--output": tmp_path / out}, {"model": tmp_path / "m.npz"})
    with pytest.raises(OutputPathError, match="a file of the aircraft folder"):
        check_distinct({"--plot": tmp_path / "ac" / "ac.toml"}, {"aircraft folder": tmp_path / "ac"})
    check_distinct({"--plot": tmp_path / "ac" / "new.png"}, {"aircraft folder": tmp_path / "ac"})
    with pytest.raises(OutputPathError, match="also written by -o/--output"):
        check_distinct({"-o/--output": tmp_path / "s.csv", "--plot": tmp_path / "." / "s.csv"})


def test_library_written_file_renamed_whole_or_removed(tmp_path):
    with pytest.raises(RuntimeError), written(tmp_path / "p.png") as tmp:
        assert tmp.suffix == ".png"
        tmp.write_bytes(b"half")
        raise RuntimeError("plot failed")
    assert list(tmp_path.iterdir()) == []


def test_stdout_dash(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(OutputPathError, match="standard output is not accepted"):
        check_output_path("-", option="--plot")
    with SafeOutput("-", allow_stdout=True) as out:
        out.write("t\n0\n")
    assert capsys.readouterr().out == "t\n0\n"
    assert list(tmp_path.iterdir()) == []  # no file named '-'


def test_missing_parent_named_with_option(tmp_path):
    with pytest.raises(OutputPathError, match=r"--plot .*does not exist"):
        check_output_path(tmp_path / "nope" / "a.png", option="--plot")
    assert check_output_path(tmp_path / "new" / "a.csv", make_parents=True) == tmp_path / "new" / "a.csv"
