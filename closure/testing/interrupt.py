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


def stop_pool(ex, pending, finished: bool) -> None:
    """Shut a ProcessPoolExecutor down: wait for it when the work `finished`; otherwise (Ctrl-C, an
    error) cancel the `pending` futures and terminate the workers at once, so a stop takes seconds."""
    if finished:
        ex.shutdown(wait=True)
        return
    for f in pending:
        f.cancel()
    procs = list((getattr(ex, "_processes", None) or {}).values())
    ex.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        p.terminate()
    for p in procs:
        p.join(5)
    # the executor's management thread notices the dead workers and ends; joined here so that
    # concurrent.futures' exit hook has nothing left to wait for
    t = getattr(ex, "_executor_manager_thread", None)
    if t is not None:
        t.join(5)
        # under load the thread may still be closing its wake-up pipe: concurrent.futures' exit hook
        # would then write to it (a traceback at exit); the interpreter still joins the thread itself
        # (it is not a daemon)
        try:
            import concurrent.futures.process as cfp

            cfp._threads_wakeups.pop(t, None)
        except Exception:  # pragma: no cover (a Python whose internals differ)
            pass
