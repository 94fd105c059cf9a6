"""``lessonkit check``: read an engineer's estimator logs (TUM, CSV, ROS 1/2 bags, MCAP) and report whether
the covariance it claims is honest (NEES, NIS, coverage, with time correlation accounted for) and how
accurate it is (ATE, RPE, drift). See :mod:`lessonkit.check.cli` for the command line and
:mod:`lessonkit.check.analysis` for the protocol.
"""
