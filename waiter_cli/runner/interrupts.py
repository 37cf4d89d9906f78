"""SIGINT (Ctrl-C) and SIGTERM while a campaign runs: the driver alone decides to stop.

:class:`StopOnSignal` installs handlers for the duration of a ``with`` block and restores
the previous ones afterwards. The first signal is recorded (``signum``); while the driver
waits for its backend (between :meth:`~StopOnSignal.arm` and :meth:`~StopOnSignal.disarm`)
it also raises :class:`Stop` in the main thread at once, wherever that thread waits. Inside
:meth:`~StopOnSignal.held` (committing a row) it is only recorded and raised when the block
ends, so a commit is never cut in half; outside the armed part (stopping the backend,
writing the outputs) it is only recorded, and the driver looks at ``signum`` afterwards.
Only the first signal acts: later ones are ignored while the stop (well under 2 s) runs.

Worker processes must not see the terminal's Ctrl-C (it goes to the whole foreground
process group): :func:`sigint_blocked` around starting a pool makes the processes (and the
pool's threads that start more of them later) inherit a blocked SIGINT, so even a worker
still importing its modules does not die with a KeyboardInterrupt traceback.
"""

from __future__ import annotations

import contextlib
import signal
import threading

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Stop(BaseException):
    """Raised by the first SIGINT/SIGTERM. A BaseException, like KeyboardInterrupt, so that
    ``except Exception`` in a backend does not swallow it."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


class StopOnSignal:
    def __init__(self):
        self.signum: int | None = None
        self._armed = False
        self._held = 0
        self._raised = False
        self._previous: dict[int, object] = {}

    def __enter__(self) -> StopOnSignal:
        if threading.current_thread() is threading.main_thread():  # elsewhere: no handlers, as before
            for s in SIGNALS:
                self._previous[s] = signal.signal(s, self._handler)
        return self

    def __exit__(self, *exc) -> None:
        for s, previous in self._previous.items():
            signal.signal(s, previous if previous is not None else signal.SIG_DFL)
        self._previous.clear()

    @property
    def stopped(self) -> bool:
        return self.signum is not None

    def _handler(self, signum: int, frame) -> None:
        if self.signum is None:
            self.signum = signum
            if self._armed and not self._held:
                self._raise()

    def _raise(self) -> None:
        if not self._raised:
            self._raised = True
            raise Stop(self.signum)

    def arm(self) -> None:
        """From here a signal raises Stop (at once if one came already): put the armed part
        in a ``try`` that catches Stop, with :meth:`disarm` in its ``finally``."""
        self._armed = True
        if self.signum is not None:
            self._raise()

    def disarm(self) -> None:
        self._armed = False

    @contextlib.contextmanager
    def held(self):
        """A block a signal must not interrupt; when armed, the Stop comes as it ends."""
        self._held += 1
        try:
            yield
        finally:
            self._held -= 1
        if self.signum is not None and self._armed and not self._held:
            self._raise()


@contextlib.contextmanager
def sigint_blocked():
    """Block SIGINT in this thread for the block: processes and threads started in it
    inherit the blocked signal (through fork and exec)."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
