"""Examples tried per entry point by the fuzz tests (see conftest.py)."""
from collections import defaultdict

COUNTS = defaultdict(lambda: {"valid": 0, "invalid": 0})


def count(entry: str, valid: bool) -> None:
    COUNTS[entry]["valid" if valid else "invalid"] += 1
