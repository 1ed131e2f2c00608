"""Starting a local Kinecorr server (the embedded default): the `kinecorr` binary from
$KINECORR_BIN or PATH, on a free loopback port, stopped on close."""

import os
import shutil
import socket
import subprocess
import time


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def find_binary() -> str:
    path = os.environ.get("KINECORR_BIN") or shutil.which("kinecorr")
    if not path or not os.access(path, os.X_OK):
        raise FileNotFoundError("no kinecorr binary: set KINECORR_BIN or put kinecorr on PATH (scripts/demo.sh builds it)")
    return path


class LocalServer:
    """A `kinecorr serve` process on 127.0.0.1; `endpoint` to connect to."""

    def __init__(self, *args: str, cwd: str | None = None, startup_timeout: float = 120.0):
        self.port = free_port()
        self.endpoint = f"tcp/127.0.0.1:{self.port}"
        self.proc = subprocess.Popen([find_binary(), "serve", "--listen", self.endpoint, *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + startup_timeout
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if line.startswith("kinecorr: serving"):
                return
            if self.proc.poll() is not None:
                raise RuntimeError(f"kinecorr serve exited with {self.proc.returncode}: {self.proc.stderr.read()[-2000:]}")
        self.close()
        raise TimeoutError(f"kinecorr serve did not start within {startup_timeout} s")

    def close(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
