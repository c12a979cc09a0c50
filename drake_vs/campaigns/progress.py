"""A campaign's progress: on a terminal one line redrawn in place (a bar, runs
done/total, rate, ETA); otherwise a plain line every few seconds (logs, CI)."""

import sys
import time

__all__ = ["Progress"]

BAR_WIDTH = 30


def _duration(seconds):
    if seconds != seconds or seconds == float("inf"):
        return "?"
    seconds = int(round(seconds))
    hours, rest = divmod(seconds, 3600)
    return f"{hours}:{rest // 60:02d}:{rest % 60:02d}" if hours else \
        f"{rest // 60:d}:{rest % 60:02d}"


class Progress:
    """Reports ``done`` of ``total`` runs on ``stream`` (stdout by default).

    ``already`` runs were done before (a resumed campaign): the rate counts only
    this session's. Plain lines come at most every ``interval_s`` seconds, and
    at the end; ``clock`` is the time source (seconds)."""

    def __init__(self, total, *, already=0, stream=None, interval_s=5.0,
                 clock=time.monotonic):
        self.total, self.done, self._already = int(total), int(already), int(already)
        self.stream = stream if stream is not None else sys.stdout
        self._interval, self._clock = interval_s, clock
        self._start = clock()
        self._last = None
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty and isatty())

    def line(self):
        """The progress text: done/total, rate [runs/s], ETA."""
        elapsed = self._clock() - self._start
        session = self.done - self._already
        rate = session / elapsed if elapsed > 0 else float("nan")
        left = self.total - self.done
        eta = left / rate if rate and rate == rate and rate > 0 else float("nan")
        if left == 0:
            eta = 0.0
        text = (f"{self.done}/{self.total} runs, "
                f"{rate:.3g} runs/s, ETA {_duration(eta)}")
        if self.tty:
            filled = int(BAR_WIDTH * self.done / self.total) if self.total else BAR_WIDTH
            text = f"[{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {text}"
        return text

    def update(self, count):
        """``count`` more runs are done."""
        self.done += int(count)
        now = self._clock()
        if self.tty:
            self.stream.write("\r" + self.line() + "\x1b[K")
            self.stream.flush()
        elif (self._last is None or now - self._last >= self._interval
              or self.done >= self.total):
            self.stream.write(self.line() + "\n")
            self.stream.flush()
            self._last = now

    def close(self):
        """Ends the redrawn line (on a terminal)."""
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()
