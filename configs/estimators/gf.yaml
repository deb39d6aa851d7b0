# The gf estimator: orb plus good-feature matching under a budget and lazy stereo, our own
# implementation after Zhao & Vela's design (docs/estimators/orb.md). `orb` holds orb's
# parameters as gf runs them: the base both designs share (orb.yaml); the rest is gf's own.
id: gf
orb:
  tracking_prior: motion_model  # as orb.yaml
good_features:
  budget: 100
  selection: stochastic_greedy
lazy_stereo: true
