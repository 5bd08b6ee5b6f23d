"""What every cephalopod package shares: the parameter kit, the node kit and the test support.

- :mod:`cephalopod_common.parameters`: declare a dataclass field's range, unit and
  description once (``param``); validation, YAML loading and flat dotted names follow.
- :mod:`cephalopod_common.ros_parameters`: such a dataclass as ROS parameters, with ranged
  descriptors, validated in ``on_set`` and applied in ``post_set``.
- :mod:`cephalopod_common.nodes`: one ``main`` for every node, header stamps, shipped files.
- :mod:`cephalopod_common.testing`: pytest fixtures for tests that start real nodes.
"""
