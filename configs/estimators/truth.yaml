# The truth baseline estimator (see docs/estimators.md).
id: truth
