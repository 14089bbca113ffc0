"""Terminal progress of a sweep: cases done of total, elapsed and remaining time."""

from __future__ import annotations

import sys

__all__ = ["NullProgress", "terminal_progress"]


class NullProgress:
    """Progress sink that shows nothing (API use, tests)."""

    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def terminal_progress(total: int, enabled: bool | None = None):
    """A tqdm bar on stderr: ``cases 3/13 [00:41<02:17]``; off when stderr is not a terminal."""
    from tqdm import tqdm

    disable = (not sys.stderr.isatty()) if enabled is None else not enabled
    return tqdm(total=total, unit="case", desc="cases", file=sys.stderr, disable=disable, dynamic_ncols=True,
                bar_format="{desc} {n_fmt}/{total_fmt} |{bar}| [elapsed {elapsed}, remaining {remaining}]")
