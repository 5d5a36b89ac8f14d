"""Ride model of a three-axle tractor in ROS 2: model, nodes, MCAP logs and verifier."""

__version__ = "0.1.0"
