"""ROS 2 nodes of the package (one node per module, each with ``main(args=None)``).

The nodes are thin: the model, the log and the verifier do the work and are importable without
a running ROS graph. Importing this package needs rclpy and the message packages.
"""
