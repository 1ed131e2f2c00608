"""Starting a local Kinecorr server (the embedded default): the `kinecorr` binary from
$KINECORR_BIN or PATH, on a free loopback port, stopped on close. The default walk is downloaded
into the cache first when it is not there (kinecorr_client.data), with this interpreter's pip."""

import ctypes
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

from . import data


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def find_binary() -> str:
    path = os.environ.get("KINECORR_BIN") or shutil.which("kinecorr")
    if not path or not os.access(path, os.X_OK):
        raise FileNotFoundError("no kinecorr binary: set KINECORR_BIN or put kinecorr on PATH (scripts/demo.sh builds it)")
    return path


def _die_with_parent() -> None:
    """Linux: the server gets SIGTERM when the process that started it dies (a killed trainer
    leaves no server behind)."""
    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


class LocalServer:
    """A `kinecorr serve` process on 127.0.0.1; `endpoint` to connect to."""

    COMMAND, READY = "serve", "kinecorr: serving"

    def __init__(self, *args: str, cwd: str | None = None, startup_timeout: float = 120.0, port: int | None = None, tls=None):
        """`tls`: a `Tls` with this server's own certificate and key (and the CA that signs its
        clients'): it then listens on a tls/ endpoint with mutual TLS."""
        self.port = port or free_port()
        self.endpoint = f"{'tls' if tls is not None else 'tcp'}/127.0.0.1:{self.port}"
        if tls is not None:
            args = (*args, "--tls-ca", str(tls.ca), "--tls-cert", str(tls.cert), "--tls-key", str(tls.key))
        # The log goes to a file, not a pipe nobody reads, so a chatty server never blocks.
        self.log = tempfile.TemporaryFile(mode="w+")
        if self.COMMAND == "serve" and "--motion" not in args and not os.environ.get("KINECORR_MOTION_DIR"):
            data.fetch_motion()
        self.proc = subprocess.Popen(
            [find_binary(), self.COMMAND, "--listen", self.endpoint, *args],
            cwd=cwd,
            stdout=subprocess.PIPE,
            stderr=self.log,
            text=True,
            env={**os.environ, "KINECORR_PYTHON": sys.executable},
            preexec_fn=_die_with_parent if sys.platform == "linux" else None,
        )
        deadline = time.monotonic() + startup_timeout
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if line.startswith(self.READY):
                threading.Thread(target=self.proc.stdout.read, daemon=True).start()
                return
            if self.proc.poll() is not None:
                self.proc.wait()
                raise RuntimeError(f"kinecorr {self.COMMAND} exited with {self.proc.returncode}: {self.log_tail()}")
        self.close()
        raise TimeoutError(f"kinecorr {self.COMMAND} did not start within {startup_timeout} s")

    def log_tail(self, chars: int = 2000) -> str:
        """The end of the server's log (stderr)."""
        self.log.flush()
        self.log.seek(0)
        return self.log.read()[-chars:]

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


class LocalRouter(LocalServer):
    """A `kinecorr router` process on 127.0.0.1 that servers (`--connect`) and clients meet at."""

    COMMAND, READY = "router", "kinecorr: routing"
