"""Fuzz counters: every fuzz test adds to COUNTS; the totals are printed at
the end of the session (the numbers quoted in docs/robustness.md)."""
from .counts import COUNTS


def pytest_terminal_summary(terminalreporter):
    if not COUNTS:
        return
    terminalreporter.write_sep("-", "robustness fuzz: examples tried per entry point")
    for name in sorted(COUNTS):
        c = COUNTS[name]
        terminalreporter.write_line(f"{name:48s} {c['valid']:5d} valid  {c['invalid']:5d} invalid")
