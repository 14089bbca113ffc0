"""Terminal progress of a sweep: steps and cases done, a live clock, and an estimate of the time left.

The sweep (:mod:`rotorstab.engine.sweep`) tells a progress sink three things:

* :meth:`StepEstimate.plan` -- the steps a case has, by kind (a row of the step table); a step that fans
  out has ``None`` runs until the step it fans out from is done, and the plan is given again then;
* :meth:`StepEstimate.step_done` -- a step finished, with its compute time, or was reused from the cache;
* :meth:`StepEstimate.case_done` -- a case ended, ok or failed (a failed case's remaining steps never run).

:class:`StepEstimate` turns that into counts and a remaining time; :class:`SweepBar` shows it on stderr.
The estimate weighs each remaining step by the mean compute time of the steps of its kind measured so far
(a response run costs far more than a stability step), and converts work into wall time at the rate
measured so far (work done per second of the sweep), which accounts for the number of workers and for the
engine's own overhead.  A reused step is done at once and costs no work, so a partly cached sweep does not
look faster than it will be.
"""

from __future__ import annotations

import logging
import sys
import threading
import time
from collections import defaultdict
from collections.abc import Mapping
from typing import Any

__all__ = ["NullProgress", "StepEstimate", "SweepBar", "TerminalLogHandler", "terminal_progress", "format_seconds"]


class NullProgress:
    """Progress sink that shows nothing (API use, tests)."""

    def plan(self, case: str, counts: Mapping[str, int | None]) -> None:
        pass

    def step_done(self, case: str, kind: str, seconds: float = 0.0, reused: bool = False) -> None:
        pass

    def case_done(self, case: str, ok: bool = True) -> None:
        pass

    def start(self) -> None:
        pass

    def update(self, n: int = 1) -> None:  # the former interface: kept for callers that count cases
        pass

    def close(self) -> None:
        pass


def format_seconds(seconds: float | None) -> str:
    """``mm:ss`` (or ``h:mm:ss``) of a duration in s; ``?`` when unknown."""
    if seconds is None:
        return "?"
    seconds = max(0, int(round(seconds)))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h:d}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


class StepEstimate(NullProgress):
    """Counts of steps and cases of a sweep and the estimated time left.

    Thread-safe: the bar's clock thread reads it while the sweep updates it.

    Parameters
    ----------
    clock : callable, optional
        Monotonic time in s (default :func:`time.perf_counter`; tests pass a fake one).
    """

    def __init__(self, clock: Any = time.perf_counter) -> None:
        self._clock = clock
        self._lock = threading.Lock()
        self._t0: float | None = None
        self._plans: dict[str, dict[str, int | None]] = {}
        self._done: dict[str, int] = defaultdict(int)  # case -> steps done
        self._done_kind: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))  # case -> kind -> done
        self._ended: dict[str, bool] = {}  # case -> ok
        self._time: dict[str, float] = defaultdict(float)  # kind -> compute time of its computed steps, s
        self._computed: dict[str, int] = defaultdict(int)  # kind -> computed steps
        self.steps_done = 0

    # -- what the sweep reports ---------------------------------------------------------------------
    def start(self) -> None:
        """Start the clock (at the first report otherwise)."""
        with self._lock:
            if self._t0 is None:
                self._t0 = self._clock()

    def plan(self, case: str, counts: Mapping[str, int | None]) -> None:
        """The steps of ``case`` by kind; ``None``: a fanned-out step whose number of runs is not known yet."""
        self.start()
        with self._lock:
            self._plans[case] = dict(counts)

    def step_done(self, case: str, kind: str, seconds: float = 0.0, reused: bool = False) -> None:
        """One step of ``case`` done: computed in ``seconds`` (s), or ``reused`` from the cache (no work)."""
        self.start()
        with self._lock:
            self._done[case] += 1
            self._done_kind[case][kind] += 1
            self.steps_done += 1
            if not reused:
                self._time[kind] += max(0.0, float(seconds))
                self._computed[kind] += 1

    def case_done(self, case: str, ok: bool = True) -> None:
        """``case`` ended; a failed case's steps not done drop out of the total."""
        self.start()
        with self._lock:
            self._ended[case] = ok

    # -- what the bar shows -------------------------------------------------------------------------
    def _guesses(self) -> dict[str, float]:
        """Runs of a fanned-out step not known yet: the mean over the cases that know theirs (1 if none)."""
        known: dict[str, list[int]] = defaultdict(list)
        unknown: set[str] = set()
        for plan in self._plans.values():
            for kind, n in plan.items():
                if n is None:
                    unknown.add(kind)
                else:
                    known[kind].append(n)
        return {k: sum(known[k]) / len(known[k]) if known[k] else 1.0 for k in unknown}

    def _case_counts(self, case: str, guesses: Mapping[str, float]) -> tuple[dict[str, float], bool]:
        """kind -> steps of the case (a guess for unknown runs), and whether any count is a guess."""
        counts, guessed = {}, False
        for kind, n in self._plans[case].items():
            if n is None:
                counts[kind], guessed = guesses[kind], True
            else:
                counts[kind] = float(n)
        return counts, guessed

    def totals(self) -> tuple[int, bool]:
        """(steps in all, whether that includes a guess of runs not known yet)."""
        with self._lock:
            total, guessed = 0.0, False
            guesses = self._guesses()
            for case in self._plans:
                if self._ended.get(case) is False:  # failed: only what it did
                    total += self._done[case]
                    continue
                counts, g = self._case_counts(case, guesses)
                total += sum(counts.values())
                guessed |= g
            return max(int(round(total)), self.steps_done), guessed

    @property
    def cases(self) -> tuple[int, int]:
        """(cases ended, cases planned)."""
        with self._lock:
            return len(self._ended), len(self._plans)

    def elapsed(self) -> float:
        """Seconds since the clock started."""
        with self._lock:
            return 0.0 if self._t0 is None else self._clock() - self._t0

    def remaining(self) -> float | None:
        """Estimated seconds left; None before any step has been computed.

        The work left is the sum, over the steps not done, of the mean compute time of their kind (a kind
        not measured yet: the mean over all computed steps); it becomes wall time at the measured rate,
        work done / elapsed.  With equal steps, half of them done after ``T`` s, the answer is ``T``.
        """
        elapsed = self.elapsed()
        with self._lock:
            work_done = sum(self._time.values())
            n_computed = sum(self._computed.values())
            if n_computed == 0 or elapsed <= 0:
                return None
            overall = work_done / n_computed
            mean = {k: self._time[k] / c for k, c in self._computed.items()}
            guesses = self._guesses()
            work_left = 0.0
            for case in self._plans:
                if case in self._ended:
                    continue
                counts, _ = self._case_counts(case, guesses)
                for kind, n in counts.items():
                    left = max(0.0, n - self._done_kind[case][kind])
                    work_left += left * mean.get(kind, overall)
            if work_done <= 0:  # steps too fast to time: count them instead
                left = sum(max(0.0, sum(self._case_counts(c, guesses)[0].values()) - self._done[c])
                           for c in self._plans if c not in self._ended)
                return elapsed * left / max(self.steps_done, 1)
            return work_left * elapsed / work_done

    def line(self) -> str:
        """``steps 41/182, cases 3/13 [elapsed 00:21, remaining 01:10]`` (``~182`` while runs are guessed)."""
        total, guessed = self.totals()
        ended, cases = self.cases
        return (f"steps {self.steps_done}/{'~' if guessed else ''}{total}, cases {ended}/{cases} "
                f"[elapsed {format_seconds(self.elapsed())}, remaining {format_seconds(self.remaining())}]")


class SweepBar(StepEstimate):
    """A tqdm bar on stderr over the steps of a sweep, redrawn every ``interval`` s so that the clock ticks.

    Parameters
    ----------
    enabled : bool, optional
        Show it (default: when stderr is a terminal).
    interval : float
        Seconds between redraws when no step finishes (default 0.5).
    file : file, optional
        Where to draw (default ``sys.stderr``).
    """

    def __init__(self, enabled: bool | None = None, interval: float = 0.5, file: Any = None,
                 clock: Any = time.perf_counter) -> None:
        super().__init__(clock)
        from tqdm import tqdm

        file = file if file is not None else sys.stderr
        self.disabled = not file.isatty() if enabled is None else not enabled
        estimate = self

        class _Bar(tqdm):
            @property
            def format_dict(self) -> dict:  # our counts and estimate, not tqdm's rate over steps
                d = super().format_dict
                total, guessed = estimate.totals()
                ended, cases = estimate.cases
                d.update(total_fmt=f"{'~' if guessed else ''}{total}", cases=f"{ended}/{cases}",
                         clock=format_seconds(estimate.elapsed()),
                         estimate=format_seconds(estimate.remaining()))
                return d

        self._bar = _Bar(total=0, unit="step", file=file, disable=self.disabled, dynamic_ncols=True,
                         mininterval=0, miniters=1,
                         bar_format="steps {n_fmt}/{total_fmt}, cases {cases} |{bar}| "
                                    "[elapsed {clock}, remaining {estimate}]")
        self._stop = threading.Event()
        self._drawn = -1.0  # time.monotonic() of the last drawing
        self._drawing = threading.Lock()
        self._thread: threading.Thread | None = None
        if not self.disabled:
            self._thread = threading.Thread(target=self._tick, args=(interval,), name="rotorstab-progress",
                                            daemon=True)
            self._thread.start()

    def _tick(self, interval: float) -> None:
        while not self._stop.wait(interval):
            self._redraw()

    def _redraw(self, soon: bool = False) -> None:
        """Draw the bar; ``soon``: after a report of the sweep, skipped if drawn less than 0.1 s ago.

        The counts cost a pass over the cases: a sweep of many fast (cached) steps must not pay one per step.
        """
        if self.disabled:
            return
        with self._drawing:  # the clock thread and the sweep: one drawing at a time, counts never going back
            now = time.monotonic()
            if soon and now - self._drawn < 0.1:
                return
            self._drawn = now
            total, _ = self.totals()
            self._bar.total = total
            self._bar.n = self.steps_done
            self._bar.refresh()

    def plan(self, case: str, counts: Mapping[str, int | None]) -> None:
        super().plan(case, counts)
        self._redraw(soon=True)

    def step_done(self, case: str, kind: str, seconds: float = 0.0, reused: bool = False) -> None:
        super().step_done(case, kind, seconds, reused)
        self._redraw(soon=True)

    def case_done(self, case: str, ok: bool = True) -> None:
        super().case_done(case, ok)
        self._redraw(soon=True)

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2)
        self._redraw()
        self._bar.close()


def terminal_progress(enabled: bool | None = None) -> SweepBar:
    """The sweep's bar on stderr: ``steps 41/182, cases 3/13 |...| [elapsed 00:21, remaining 01:10]``.

    Parameters
    ----------
    enabled : bool, optional
        Show it; by default only when stderr is a terminal.
    """
    return SweepBar(enabled)


class TerminalLogHandler(logging.Handler):
    """Log records on stderr (looked up at each record), written above a progress bar rather than through it.

    Parameters
    ----------
    level : int, optional
        Records at or above it pass, and so do a run's status lines (records logged with
        ``extra={"status": True}``: what runs, the cluster, its dashboard) while it is ``WARNING`` or lower.
        None (the command line without ``--log-level``): only the status lines, and only when stderr is a
        terminal, as the progress bar; the command reports warnings and errors in its own words, once.
        Records logged with ``extra={"terminal": False}`` (already said by the command) never pass.
    """

    def __init__(self, level: int | None = None) -> None:
        super().__init__(logging.DEBUG)
        self.threshold = level
        self.setFormatter(logging.Formatter("rotorstab: %(message)s"))

    def filter(self, record: logging.LogRecord) -> bool:
        if getattr(record, "terminal", True) is False:  # said on the terminal in other words already
            return False
        status = bool(getattr(record, "status", False))
        if self.threshold is None:
            return status and sys.stderr.isatty()
        if record.levelno >= self.threshold:
            return bool(super().filter(record))
        return status and self.threshold <= logging.WARNING

    def format(self, record: logging.LogRecord) -> str:
        text = super().format(record)
        if record.levelno >= logging.WARNING:
            text = text.replace("rotorstab: ", f"rotorstab: {record.levelname.lower()}: ", 1)
        return text

    def emit(self, record: logging.LogRecord) -> None:
        try:
            text = self.format(record)
            if "tqdm" in sys.modules:  # clears the bars, writes, redraws them
                from tqdm import tqdm

                tqdm.write(text, file=sys.stderr)
            else:
                sys.stderr.write(text + "\n")
                sys.stderr.flush()
        except Exception:
            self.handleError(record)
