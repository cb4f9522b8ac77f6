"""Progress of long work on stderr: a bar on a terminal, a line every few seconds elsewhere
(a log file or CI shows that the work moves, too)."""

import math
import os
import sys
import time
from collections.abc import Callable
from typing import TextIO


def _line_every_s() -> float:
    """Seconds between progress lines off a terminal: AUVSIM_PROGRESS_EVERY_S, else 10."""
    try:
        value = float(os.environ.get("AUVSIM_PROGRESS_EVERY_S", "10"))
    except ValueError:
        return 10.0
    return value if 0.0 <= value < math.inf else 10.0  # nan and negatives: the default


LINE_EVERY_S = _line_every_s()


class Progress:
    """Counts `done` out of `total` units of work; call update() or advance(), then close()."""

    def __init__(
        self,
        total: float,
        label: str,
        unit: str,
        stream: TextIO | None = None,
        every_s: float = LINE_EVERY_S,
        clock: Callable[[], float] = time.monotonic,
    ):
        self.total, self.label, self.unit = total, label, unit
        self.stream = stream or sys.stderr
        self.done = 0.0
        self.detail = ""  # what is going on now (a slow task's name, say), after the count
        self._every_s, self._clock = every_s, clock
        self._start = self._last = clock()
        self._bar = None
        self._shown: tuple[float, str] | None = None  # (done, detail) of the last line
        if self.stream.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=total, desc=label, unit=unit, leave=False, file=self.stream)

    def update(self, done: float) -> None:
        self.done = done
        if self._bar is not None:
            self._bar.n = round(done, 3)
            self._bar.refresh()
        elif self._clock() - self._last >= self._every_s:
            self._line()

    def set_detail(self, text: str) -> None:
        """Show `text` after the count from now on ("" for nothing); off a terminal a new
        text is printed at once unless a line was printed less than the line rate ago (a
        detail that changes every second must not print a line every second)."""
        if text == self.detail:
            return
        self.detail = text
        if self._bar is not None:
            self._bar.set_postfix_str(text)
        elif text and self._clock() - self._last >= self._every_s:
            self._line()

    def advance(self, n: float = 1) -> None:
        self.update(self.done + n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
        elif (self.done, self.detail) != self._shown:  # not the last line again
            self._line()

    def _line(self) -> None:
        now = self._clock()
        self._last, self._shown = now, (self.done, self.detail)
        share = 100.0 * self.done / self.total if self.total else 100.0
        # one write, newline included: print writes the text and its end separately, and a
        # Ctrl-C between the two left "auvsim: interrupted" on the progress line (seen in CI)
        self.stream.write(
            f"{self.label}: {self.done:g}/{self.total:g} {self.unit} ({share:.0f} %), "
            f"{now - self._start:.0f} s" + (f"; {self.detail}" if self.detail else "") + "\n"
        )
        self.stream.flush()

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, exc_type, *_) -> None:
        if exc_type is None:
            self.close()
        elif self._bar is not None:  # a failed run says so itself; no closing line
            self._bar.close()
