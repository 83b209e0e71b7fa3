"""`suspviz run --spawn` against a real receiver: the viewer that `--spawn` starts is replaced
by the same executable of rerun-sdk 0.36.3 serving gRPC without a window (a wrapper named
`rerun` first on PATH), so the run streams to a real Rerun server. Whether the receiver stays
or goes away in the middle of the run, the run ends, and its files are whole."""

import os
import signal
import socket
import stat
import subprocess
import time
from pathlib import Path

import pytest

from conftest import ROOT, suspviz
from test_rrd import rerun_cli, rrd_files

# `rerun::spawn`'s default port.
PORT = 9876


def listening(port: int) -> bool:
    with socket.socket() as s:
        s.settimeout(0.2)
        return s.connect_ex(("127.0.0.1", port)) == 0


def wrapper(tmp: Path) -> Path:
    """A folder holding `rerun`: the real executable serving gRPC, its pid in `viewer.pid`."""
    bin_dir = tmp / "bin"
    bin_dir.mkdir()
    exe = bin_dir / "rerun"
    exe.write_text(f'#!/bin/sh\necho $$ > "{tmp}/viewer.pid"\nexec "{rerun_cli()}" --serve-grpc "$@"\n')
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    return bin_dir


@pytest.mark.parametrize("receiver", ["stays", "is_killed"])
def test_spawn_streams_to_a_real_server_and_writes_whole_files(receiver, tmp_path):
    assert not listening(PORT), f"port {PORT} is taken: --spawn would not start its own viewer"
    env = dict(os.environ, PATH=f"{wrapper(tmp_path)}:{os.environ['PATH']}")
    out = tmp_path / "out"
    # Into a file, not a pipe: the viewer outlives the run (as it does for a user) and would
    # hold a pipe open.
    log = tmp_path / "run.log"
    with log.open("w") as f:
        run = subprocess.Popen(
            [suspviz(), "run", str(ROOT / "scenarios/hybrid_ad.toml"), "--spawn", "--out", str(out), "--quiet"],
            env=env, stdout=f, stderr=f)
    pid_file = tmp_path / "viewer.pid"
    viewer = None
    try:
        deadline = time.monotonic() + 60
        while not (pid_file.exists() and listening(PORT)):
            assert run.poll() is None or pid_file.exists(), f"the run ended without starting the viewer: {log.read_text()}"
            assert time.monotonic() < deadline, "the spawned server never listened"
            time.sleep(0.02)
        viewer = int(pid_file.read_text())
        if receiver == "is_killed":
            os.kill(viewer, signal.SIGKILL)
        try:
            run.wait(timeout=120)
        except subprocess.TimeoutExpired:
            run.kill()
            pytest.fail(f"the run did not end in two minutes with a server that {receiver.replace('_', ' ')}")
    finally:
        if viewer is not None:
            try:
                os.kill(viewer, signal.SIGKILL)
            except ProcessLookupError:
                pass
    err = log.read_text()
    assert run.returncode == 0, err
    assert "panicked" not in err, err
    folder = out / "hybrid_ad"
    files = {f.name for f in rrd_files(folder)}
    assert files == {"sweeps.rrd", "timeseries.rrd"}, files
    for f in rrd_files(folder):
        p = subprocess.run([rerun_cli(), "rrd", "verify", str(f)], capture_output=True, text=True)
        assert p.returncode == 0, f"{f.name}: {p.stdout}\n{p.stderr}"
