# The long native calls of an operator in a worker thread, with progress and cancel; no bpy.
#
# An operator's body is a generator: it reads and checks on the main thread, yields one Work
# (the native call, which takes a `progress` keyword and releases the GIL), gets its result
# back at the yield (or its exception raised there) and writes on the main thread. A Runner
# drives it: `run_here()` blocks (execute; SIGINT cancels), `start()` / `poll()` / `cancel()`
# serve a modal operator's timer. A cancelled call raises the core's Cancelled in the worker:
# the generator is closed at its yield, so nothing after it runs and nothing was written.

import signal
import threading


class Work:
    """One native call: `call(progress)`; `label` names it in the status text."""

    def __init__(self, label, call):
        self.label = label
        self.call = call


class Runner:
    def __init__(self, steps, cancelled_type):
        self._steps = steps
        self._cancelled_type = cancelled_type
        self._cancel = threading.Event()
        self._thread = None
        self._outcome = None      # ('value', x) or ('error', exc) of the Work
        self.done, self.total = 0, 0
        self.result = None        # what the generator returned, once it is through
        try:
            self.work = next(steps)
        except StopIteration as stop:   # it failed (or finished) before any Work
            self.work, self.result = None, stop.value

    @property
    def finished(self):
        return self.work is None

    def _progress(self, done, total):
        self.done, self.total = int(done), int(total)
        return not self._cancel.is_set()

    def _run(self):
        try:
            self._outcome = ('value', self.work.call(self._progress))
        except BaseException as exc:  # noqa: BLE001  (handed to the main thread)
            self._outcome = ('error', exc)

    def start(self):
        """Start the Work in a worker thread (no-op when finished already)."""
        if self.work is not None and self._thread is None:
            self._thread = threading.Thread(target=self._run, name="polycube: " + self.work.label,
                                            daemon=True)
            self._thread.start()

    def cancel(self):
        self._cancel.set()

    @property
    def cancelled(self):
        return self._cancel.is_set()

    def poll(self, timeout=0.0):
        """The generator's result once its Work is done and the rest of it ran (on this, the
        main thread); None while the Work runs or when it was cancelled (`cancelled`)."""
        if self.work is None:
            return self.result
        self._thread.join(timeout)
        if self._thread.is_alive():
            return None
        kind, value = self._outcome
        self.work = None
        # Cancelled: by the core, or after a call that cannot stop (its result is dropped).
        if self.cancelled or (kind == 'error' and isinstance(value, self._cancelled_type)):
            self._cancel.set()
            self._steps.close()
            return None
        try:
            self.work = (self._steps.send(value) if kind == 'value'
                         else self._steps.throw(value))
        except StopIteration as stop:
            self.result = stop.value
            return self.result
        raise RuntimeError("an operator yields one Work")

    def run_here(self, interval=0.05):
        """Run to the end, blocking; Ctrl-C (SIGINT) on the main thread cancels. The result,
        or None when cancelled."""
        if self.work is None:
            return self.result
        previous = None  # the handler first: a Ctrl-C as soon as the worker starts cancels it
        if threading.current_thread() is threading.main_thread():
            previous = signal.signal(signal.SIGINT, lambda *a: self.cancel())
        try:
            self.start()
            while True:
                result = self.poll(interval)
                if result is not None or self.finished:
                    return result
        finally:
            if previous is not None:
                signal.signal(signal.SIGINT, previous)
