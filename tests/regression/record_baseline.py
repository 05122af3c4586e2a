"""Print the restructuring-regression ATE values (run once, at the commit before issue 14)."""

from tests.regression.test_restructure_regression import CASES, ate_by_estimator

for case in CASES:
    print(case, ate_by_estimator(case))
