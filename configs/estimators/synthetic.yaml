# The synthetic baseline estimator (see docs/estimators.md).
id: synthetic
drift_percent: 1.0        # % of distance travelled
yaw_drift_deg_per_m: 0.1
noise_sigma_p: 0.005      # m
noise_sigma_q: 0.002      # rad
