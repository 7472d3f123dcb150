"""Unit conversions and provenance."""

import math

import pytest

from grains.provenance import CODE_SHA256, provenance
from grains.units import free_fall_time, runout


def test_free_fall_time_and_runout():
    assert free_fall_time(20.0) == pytest.approx(math.sqrt(40.0))
    assert runout(60.0, 20.0) == 2.0
    with pytest.raises(ValueError, match="r0"):
        free_fall_time(-1.0)


def test_provenance_records_versions_commit_and_code():
    p = provenance()
    assert p["versions"]["pymunk"] and p["versions"]["numpy"]
    assert p["git_commit"]
    assert p["code_sha256"] == CODE_SHA256 and len(CODE_SHA256) == 64
