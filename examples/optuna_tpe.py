"""Optuna's TPE sampler over the paper vehicle's spring rate and VSA spring rate: the
softest ride (least ride frequency) that keeps the wheel-lift margin at least 0.05. Trials
are asked in batches and each batch is one `pushrod eval` call (evaluated in parallel).

    python3 examples/optuna_tpe.py [--batches 8] [--batch-size 8]

Prints the best trial. Needs `pip install optuna`.
"""

import argparse

import optuna

from pushrod_eval import LOWER, UPPER, VARIABLES, evaluate, number

MIN_MARGIN = 0.05
# Ride frequency added per unit of margin below MIN_MARGIN [Hz].
PENALTY_HZ = 100.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batches", type=int, default=8)
    parser.add_argument("--batch-size", type=int, default=8)
    args = parser.parse_args()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        direction="minimize", sampler=optuna.samplers.TPESampler(seed=1)
    )
    for _ in range(args.batches):
        trials = [study.ask() for _ in range(args.batch_size)]
        points = [
            [t.suggest_float(name, lo, hi) for name, lo, hi in zip(VARIABLES, LOWER, UPPER)]
            for t in trials
        ]
        for trial, row in zip(trials, evaluate(points)):
            if row["status"] != "ok":
                # A failed design (e.g. travel_limit): Optuna learns to avoid the region.
                study.tell(trial, state=optuna.trial.TrialState.FAIL)
                continue
            margin = number(row, "wheel_lift_margin")
            value = number(row, "ride_frequency_hz")
            value += PENALTY_HZ * max(0.0, MIN_MARGIN - margin)
            trial.set_user_attr("wheel_lift_margin", margin)
            study.tell(trial, value)
    best = study.best_trial
    print("trial,value," + ",".join(VARIABLES) + ",wheel_lift_margin")
    print(
        ",".join(
            [str(best.number), repr(best.value)]
            + [repr(best.params[name]) for name in VARIABLES]
            + [repr(best.user_attrs["wheel_lift_margin"])]
        )
    )


if __name__ == "__main__":
    main()
