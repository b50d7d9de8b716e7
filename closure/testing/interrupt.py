"""Ctrl-C held back while a folder moves from one whole state to the next.

A Python-level SIGINT handler, not a blocked signal: `pthread_sigmask` blocks the signal for the
calling thread only, and a process-directed SIGINT is then delivered to another thread (numba's or
OpenBLAS's workers), whose C handler still makes the main thread raise KeyboardInterrupt between two
bytecodes of the section. Python runs signal handlers in the main thread only, so a flag tested there
is race-free."""

from __future__ import annotations

import contextlib
import signal
import threading


class SigintDeferred:
    """While installed, SIGINT raises KeyboardInterrupt as usual, except inside `section()`,
    where it is held until the section ends: a log line is written whole or not at all."""

    def __init__(self):
        self.critical = self.pending = False
        self.old = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread() and \
                signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            self.old = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc):
        if self.old is not None:
            signal.signal(signal.SIGINT, self.old)

    def _handler(self, signum, frame):
        if self.critical:
            self.pending = True
        else:
            self._stop()

    def _stop(self):
        # from the first Ctrl-C on, further ones are ignored while the workers are stopped and the log
        # closed (a second one during that cleanup used to hang or print a traceback); restored at exit
        with contextlib.suppress(ValueError):
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        raise KeyboardInterrupt

    @contextlib.contextmanager
    def section(self):
        self.critical = True
        try:
            yield
        finally:
            self.critical = False
            if self.pending:
                self.pending = False
                self._stop()
