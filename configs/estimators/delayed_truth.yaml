# The delayed_truth baseline estimator (see docs/estimators.md).
id: delayed_truth
