"""One trial at a time in a child interpreter, for backends whose worker must outlive a
crashing trial (the ``dask`` backend keeps one :class:`TrialProcess` per Dask worker thread).

A segfault, SIGKILL or timeout of a trial kills only the child; the trial becomes an
``error`` row worded as the ``local`` backend words it, and the next trial starts a new
child. The child keeps running trials of the same campaign (imports paid once) unless the
kind wants a fresh process per trial (``one_shot``); another campaign gets a new child (no
cache of one campaign leaks into the next). The child sends the C libraries' prints to the
campaign's ``worker.log`` (:func:`init_worker`; devnull if that folder is not on this
machine), ignores SIGINT (the driver handles interrupts and stops the workers) and exits
when its parent goes away.

The campaign travels as one compressed pickled *payload* (:func:`make_payload`): the
resolved campaign, the contents of the kind's input files (the navigation map: the
driver's copy, whatever is on the worker's disk) and the driver's waiter version. The child
checks the version and the digests of the robot models it would read: a worker with another
waiter install fails its trials with one clear reason instead of producing other rows.

Pipes: 8-byte big-endian length + pickle; requests on the child's stdin, replies on a
duplicate of its original stdout (fd 1 itself goes to the log).
"""

from __future__ import annotations

import hashlib
import os
import pickle
import select
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
import zlib
from pathlib import Path

HEADER = struct.Struct(">Q")
START_TIMEOUT_S = 300.0  # interpreter start and imports on a loaded machine, before the trial's own clock


def make_payload(resolved) -> bytes:
    """The campaign as the child receives it (built once in the driver)."""
    from waiter_cli.campaigns.registry import get_kind
    from waiter_cli.version import __version__

    kind = get_kind(resolved.campaign.kind)
    files = {label: Path(p).read_bytes() for label, p in kind.input_files(resolved.params, resolved).items()
             if Path(p).is_file()}
    return zlib.compress(pickle.dumps({"resolved": resolved, "files": files, "version": __version__},
                                      protocol=pickle.HIGHEST_PROTOCOL))


def _write_frame(fd: int, obj) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    view = memoryview(HEADER.pack(len(data)) + data)
    while view:
        view = view[os.write(fd, view):]


def _read_exact(fd: int, n: int, deadline: float | None) -> bytes | None:
    """``n`` bytes, None at end of file; TimeoutError past ``deadline`` (time.monotonic)."""
    chunks = []
    while n:
        if deadline is not None:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                raise TimeoutError
        b = os.read(fd, min(n, 1 << 20))
        if not b:
            return None
        chunks.append(b)
        n -= len(b)
    return b"".join(chunks)


def _read_frame(fd: int, deadline: float | None = None):
    head = _read_exact(fd, HEADER.size, deadline)
    if head is None:
        return None
    body = _read_exact(fd, HEADER.unpack(head)[0], deadline)
    return None if body is None else pickle.loads(body)


class TrialProcess:
    """The parent side: runs trials in a child interpreter, restarting it after a crash.
    ``start()`` only launches the child (its imports overlap whatever the caller does next);
    ``run()`` waits for it to be ready before the trial's clock starts."""

    def __init__(self):
        self.proc: subprocess.Popen | None = None
        self.ready = False
        self.sent: bytes | None = None  # digest of the payload the child holds
        self.aborted = False

    def start(self) -> None:
        root = str(Path(__file__).resolve().parents[3])  # the same waiter as this process's
        code = (f"import sys; sys.path[0] = {root!r}; "
                "from waiter_cli.runner.backends.subproc import main; main()")
        self.proc = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, bufsize=0, start_new_session=True)
        self.ready, self.sent = False, None

    def _await_ready(self) -> None:
        if _read_frame(self.proc.stdout.fileno(), time.monotonic() + START_TIMEOUT_S) is None:
            raise EOFError
        self.ready = True
        self.proc.stderr.close()  # the child's fd 2 is a log file from now on

    def kill(self) -> None:
        """Kill the child now, from another thread (the trial waiting on it gets EOF); sets
        ``aborted`` so the caller knows the error row is not the trial's."""
        proc = self.proc
        if proc is not None and proc.poll() is None:
            self.aborted = True
            proc.kill()

    def stop(self) -> None:
        proc, self.proc = self.proc, None
        if proc is not None:
            if proc.poll() is None:
                proc.kill()
            proc.wait()
            for f in (proc.stdin, proc.stdout, proc.stderr):
                f.close()

    def _died(self) -> str:
        proc = self.proc
        code = proc.wait()
        last = ""
        if not self.ready:  # died while starting: its last line of stderr says why (an ImportError, ...)
            lines = proc.stderr.read().decode(errors="replace").strip().splitlines()
            last = f": {lines[-1][:300]}" if lines else ""
        self.stop()
        return f"worker process died (exit code {code}){last}"

    def run(self, payload: bytes, trial: int, seed: int, timeout: float, log_path: str | None,
            one_shot: bool = False) -> tuple[dict, dict]:
        """(row, artifacts) of ``trial``; never raises for what the trial did. ``one_shot``:
        this child runs no other trial (a new one is started for the next)."""
        from waiter_cli.runner.worker import error_row

        key = hashlib.blake2b(payload, digest_size=16).digest()
        if self.proc is not None and (self.proc.poll() is not None or self.sent not in (None, key)):
            self.stop()  # dead, or it ran another campaign (whose caches must not leak into this one)
        try:
            for attempt in (0, 1):
                if self.proc is None:
                    self.start()
                if not self.ready:
                    self._await_ready()
                try:
                    _write_frame(self.proc.stdin.fileno(), (None if key == self.sent else payload, trial, seed,
                                                            log_path))
                    break
                except BrokenPipeError:  # it died while idle: once more in a new child
                    if attempt:
                        raise
                    self.stop()
            self.sent = key
            reply = _read_frame(self.proc.stdout.fileno(), time.monotonic() + timeout)
        except TimeoutError:
            self.stop()
            return error_row(trial, seed, "timeout", f"trial exceeded {timeout:g} s"), {}
        except (EOFError, BrokenPipeError):
            return error_row(trial, seed, "worker", self._died()), {}
        if reply is None:
            return error_row(trial, seed, "worker", self._died()), {}
        if one_shot:
            self.stop()
            self.start()  # the next trial's child, importing while this row travels
        return reply


# ---- the child ---------------------------------------------------------------------------


def _materialise(files: dict[str, bytes]) -> dict[str, Path]:
    """Write shipped input files into a content-addressed temporary folder (shared by the
    children on this machine; labels are relative paths, so a map YAML and its image stay
    side by side); label -> local path."""
    h = hashlib.sha256()
    for label, data in sorted(files.items()):
        h.update(label.encode() + b"\0" + hashlib.sha256(data).digest())
    root = Path(tempfile.gettempdir()) / f"waiter-inputs-{os.getuid()}" / h.hexdigest()[:16]
    out = {}
    for label, data in sorted(files.items()):
        parts = Path(label).parts
        if not parts or Path(label).is_absolute() or ".." in parts:
            raise ValueError(f"bad input file label {label!r}")
        path = root.joinpath(*parts)
        if not path.is_file() or path.read_bytes() != data:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f".{path.name}.{os.getpid()}")
            tmp.write_bytes(data)
            os.replace(tmp, path)
        out[label] = path
    return out


def _prepare(payload: bytes):
    """(resolved, problem): what the trials run on, or why this worker cannot run them."""
    from waiter_cli.config.resolved import file_digest
    from waiter_cli.paths import robot_models_dir, use_shipped_inputs
    from waiter_cli.version import __version__

    try:
        data = pickle.loads(zlib.decompress(payload))
    except Exception as exc:  # another waiter install: classes that do not unpickle
        return None, f"cannot read the campaign ({type(exc).__name__}: {exc}); install the driver's waiter here"
    resolved = data["resolved"]
    if data["version"] != __version__:
        return None, f"waiter {__version__} on this worker, {data['version']} on the driver"
    for label, digest in sorted(resolved.inputs.items()):
        if label.startswith("robot_models/"):
            path = robot_models_dir() / label.split("/", 1)[1]
            if (file_digest(path) if path.is_file() else "missing") != digest:
                return None, f"{label} on this worker differs from the driver's; install the same waiter wheel"
    try:
        use_shipped_inputs(_materialise(data["files"]))
    except (OSError, ValueError) as exc:
        return None, f"cannot write the campaign's input files here: {exc}"
    return resolved, None


def _watch_parent() -> None:
    ppid = os.getppid()

    def watch():
        while os.getppid() == ppid:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _log_to(log_path: str | None) -> None:
    from waiter_cli.runner.worker import init_worker

    try:
        init_worker(log_path if log_path and os.path.isdir(os.path.dirname(log_path)) else None)
    except OSError:  # the driver's folder is not writable from here
        init_worker(None)


def main() -> None:
    """The child's loop: read (payload or None, trial, seed, log path), reply (row, artifacts)."""
    proto_in, proto_out = os.dup(0), os.dup(1)
    null = os.open(os.devnull, os.O_RDONLY)
    os.dup2(null, 0)
    os.close(null)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _watch_parent()
    from waiter_cli.runner.worker import error_row, run_one

    _log_to(None)  # C libraries' prints while importing: nowhere
    _write_frame(proto_out, ("ready", os.getpid()))
    resolved, problem, log = None, "no campaign received", None
    while True:
        req = _read_frame(proto_in)
        if req is None:
            break
        payload, trial, seed, log_path = req
        if log_path != log:
            _log_to(log_path)
            log = log_path
        if payload is not None:
            resolved, problem = _prepare(payload)
        if problem is not None:
            reply = error_row(trial, seed, "worker", problem), {}
        else:
            reply = run_one(resolved, trial)
        _write_frame(proto_out, reply)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)
