# The orb estimator: our own implementation of the ORB-SLAM2 stereo design, loosely
# coupled with the IMU through the fusion filter (docs/estimators/orb.md). Its SLAM core
# runs the base it shares with gf, the parameters' defaults (`clbench config schema`;
# docs/estimators/orb.md "One base for orb and gf"): gf differs only in its own fields.
id: orb
tracking_prior: motion_model  # the published design: vision-only tracking from its own poses, fused with the IMU afterwards; imu predicts from the fusion filter (docs/estimators/orb.md)
