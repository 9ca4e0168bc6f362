"""`make test` runs on two pytest-xdist workers: the quick workbook's tests, the browser tests
and the Ray tests each stay on one worker (tests/conftest.py), so the notebooks run once."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import xdist_group_of


class _Item:
    def __init__(self, name="test_x.py", fixtures=(), markers=()):
        self.path = Path("tests") / name
        self.fixturenames = list(fixtures)
        self._markers = {m: getattr(pytest.mark, m) for m in markers}

    def get_closest_marker(self, name):
        return self._markers.get(name)


def test_tests_that_share_the_workbook_browser_or_ray_are_grouped():
    assert xdist_group_of(_Item(fixtures=["tmp_path", "quick_workbook"])) == "workbook"
    assert xdist_group_of(_Item("test_browser.py")) == "browser"
    assert xdist_group_of(_Item(markers=["ray"])) == "ray"
    assert xdist_group_of(_Item(fixtures=["tmp_path"], markers=["slow"])) is None


def test_this_run_marks_its_workbook_tests(request):
    """The markers are added, and on an xdist worker under --dist loadgroup they reached the
    node ids that the scheduler groups by (``...@workbook``): otherwise each worker would run
    the whole quick workbook."""
    # on a worker xdist sets option.dist to "no" and option.loadgroup to the controller's choice
    loadgroup = bool(request.config.getoption("loadgroup", False))
    on_worker = hasattr(request.config, "workerinput")
    for item in request.session.items:
        if "quick_workbook" in item.fixturenames:
            assert item.get_closest_marker("xdist_group").args == ("workbook",)
            if loadgroup and on_worker:
                assert item.nodeid.endswith("@workbook"), item.nodeid
