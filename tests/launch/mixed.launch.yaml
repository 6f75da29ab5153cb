# A mixed graph for tests/test_interop_rclpy.py: the twin on the launcher's runtime (rclpy),
# the recorder on the built-in runtime (launch_ros's node env entries).
launch:
- arg: {name: bag}
- node:
    pkg: worm_sim
    exec: twin
    name: twin
    namespace: worm
- node:
    pkg: worm_bag
    exec: record
    name: recorder
    args: --output=$(var bag) /worm/joint_states
    env:
    - {name: WORM_RUNTIME, value: dds}
