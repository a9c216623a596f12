"""The result.json of a finished `rubblequake shake` or `run` directory, read the same way by the
plotting scripts of validation/ (plot_taps.py, plot_rise_vs_loudest.py)."""
import json
import os


def read_result(directory, program):
    """The parsed result.json of `directory`; exits with one line naming `program` when it is absent or corrupt."""
    path = os.path.join(directory, "result.json")
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise SystemExit("%s: error: '%s' is not a finished run (%s)" % (program, directory, e))
