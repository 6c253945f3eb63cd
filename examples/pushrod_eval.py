"""Evaluate design points with `pushrod eval`: one process per batch, points on its
standard input, one CSV row per point back (in the same order), parsed with the standard
library. Shared by the pymoo and Optuna examples.

The binary is `pushrod` on the PATH, or the one named by the PUSHROD environment variable.
"""

import csv
import io
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SPEC = os.path.join(HERE, "spring_vsa.json")
PUSHROD = os.environ.get("PUSHROD", "pushrod")

# The spec's variables (their names head the points' columns) with their bounds.
VARIABLES = ["spring_rate", "vsa_spring_rate"]
LOWER = [20000.0, 0.0]
UPPER = [80000.0, 60000.0]


def evaluate(points, threads=None):
    """Rows of `pushrod eval` for a list of points (each a sequence of the VARIABLES'
    values): dicts keyed by the plain column names (`wheel_lift_margin`, `status`, ...)."""
    lines = [",".join(VARIABLES)]
    lines += [",".join(repr(float(x)) for x in point) for point in points]
    command = [PUSHROD, "eval", SPEC, "--points", "-", "--plain-headers"]
    if threads:
        command += ["--threads", str(threads)]
    done = subprocess.run(
        command, input="\n".join(lines) + "\n", capture_output=True, text=True
    )
    if done.returncode != 0:
        # Exit code 2: the spec or the points were refused, one line per problem.
        sys.exit(f"pushrod eval failed ({done.returncode}):\n{done.stderr}")
    rows = list(csv.DictReader(io.StringIO(done.stdout)))
    assert len(rows) == len(points), (len(rows), len(points))
    return rows


def number(row, column):
    """A metric cell as a float (None when empty: a failed design has no metrics)."""
    return float(row[column]) if row[column] != "" else None
