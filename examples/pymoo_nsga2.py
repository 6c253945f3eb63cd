"""NSGA-II from pymoo over the paper vehicle's spring rate and VSA spring rate:
maximise the wheel-lift margin, minimise the ride frequency. Each generation is one
`pushrod eval` call (pushrod evaluates the population in parallel).

    python3 examples/pymoo_nsga2.py [--population 16] [--generations 10]

Prints the final non-dominated set as CSV. Needs `pip install pymoo`.
"""

import argparse

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import Problem
from pymoo.optimize import minimize

from pushrod_eval import LOWER, UPPER, VARIABLES, evaluate, number

# A failed design (status other than ok) is dominated by every ok one.
FAILED = 1e9


class Suspension(Problem):
    def __init__(self):
        super().__init__(
            n_var=len(VARIABLES), n_obj=2, xl=np.array(LOWER), xu=np.array(UPPER)
        )

    def _evaluate(self, x, out, *args, **kwargs):
        objectives = []
        for row in evaluate(x.tolist()):
            if row["status"] == "ok":
                # pymoo minimises: the margin is negated.
                objectives.append(
                    [-number(row, "wheel_lift_margin"), number(row, "ride_frequency_hz")]
                )
            else:
                objectives.append([FAILED, FAILED])
        out["F"] = np.array(objectives)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--population", type=int, default=16)
    parser.add_argument("--generations", type=int, default=10)
    args = parser.parse_args()
    result = minimize(
        Suspension(),
        NSGA2(pop_size=args.population),
        ("n_gen", args.generations),
        seed=1,
        verbose=False,
    )
    print(",".join(VARIABLES + ["wheel_lift_margin", "ride_frequency_hz"]))
    for x, f in sorted(zip(result.X.tolist(), result.F.tolist()), key=lambda p: p[1][1]):
        print(",".join(repr(v) for v in x + [-f[0], f[1]]))


if __name__ == "__main__":
    main()
