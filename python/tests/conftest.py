"""What the tests of the Python package share: the rubblequake executable (RQ_EXE, which ctest
sets; build/bin/rubblequake otherwise) and the small runs, made once per session.

The small run is the C++ pipeline tests' (tests/support.h small_run_prm): the ci preset with a
bed of 150 fines and 2 M in 1.6 m x 1.6 m x 12 m and 2 s of shaking, a whole run in seconds."""
import os
import subprocess

import pytest

import rubblequake

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

SMALL_RUN_PRM = """subsection History
 set Schedule = see
end
subsection Regolith bin
 subsection Bed
  set Fines S count = 150
  set Medium M count = 2
  set Large L count = 0
  set Box x = 1.6
  set Box y = 1.6
  set Box height = 12
 end
 subsection Shaking
  set Budget time = 2
 end
end
"""
# The same bed and shaking for an ensemble of two histories (members member-00, member-01).
ENSEMBLE_PRM = "subsection History\n set Histories = 2\nend\n" + SMALL_RUN_PRM


@pytest.fixture(scope="session")
def rq_exe():
    exe = os.environ.get("RQ_EXE", os.path.join(REPO, "build", "bin", "rubblequake"))
    if not os.access(exe, os.X_OK):
        pytest.fail("no rubblequake executable at %s (set RQ_EXE)" % exe)
    return exe


@pytest.fixture(scope="session")
def cli(rq_exe):
    """Runs `rubblequake ARGS...`; returns the CompletedProcess (text)."""
    def call(*args):
        return subprocess.run([rq_exe, *map(str, args)], capture_output=True, text=True)
    return call


@pytest.fixture(scope="session")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("rq")


@pytest.fixture(scope="session")
def small_run(work):
    """The small run, by rubblequake.run (the pipeline in this process)."""
    return rubblequake.run(SMALL_RUN_PRM, work / "small", preset="ci", cache=work / "cache", bed_cache=False,
                           figures=False)


@pytest.fixture(scope="session")
def ensemble_run(work):
    return rubblequake.run(ENSEMBLE_PRM, work / "ensemble", preset="ci", cache=work / "cache", figures=False)
