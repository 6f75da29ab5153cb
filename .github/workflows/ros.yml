# CI for forks on GitHub: the workspace on ROS 2 Jazzy (colcon build and test in the ros:jazzy
# container, Python 3.12), and ./dev test without ROS on Python 3.11.
name: ros

on:
  push:
  pull_request:
  workflow_dispatch:

permissions:
  contents: read

concurrency:
  group: ${{ github.workflow }}-${{ github.ref }}
  cancel-in-progress: true

env:
  PYBULLET_VERSION: '3.2.7'

jobs:
  colcon:
    name: colcon build and test (Jazzy)
    runs-on: ubuntu-latest
    container: ros:jazzy
    timeout-minutes: 90
    defaults:
      run:
        shell: bash
    env:
      # Ubuntu 24.04's Python is externally managed; pip installs go to /usr/local.
      PIP_BREAK_SYSTEM_PACKAGES: '1'
      PIP_NO_CACHE_DIR: '1'
    steps:
      - uses: actions/checkout@v4
      - name: Build tools
        run: |
          apt-get update
          apt-get install -y --no-install-recommends build-essential python3-dev python3-pip \
            python3-numpy python3-setuptools python3-wheel
      # pybullet has no wheel for Python 3.12: build it once from the sdist, then cache it.
      - name: Cache the pybullet wheel
        id: pybullet
        uses: actions/cache@v4
        with:
          path: .wheels
          key: pybullet-${{ env.PYBULLET_VERSION }}-jazzy-${{ runner.arch }}
      - name: Build the pybullet wheel
        if: steps.pybullet.outputs.cache-hit != 'true'
        run: |
          pip wheel --no-deps --no-build-isolation --wheel-dir .wheels \
            "pybullet==${PYBULLET_VERSION}"
      - name: rosdep
        run: |
          rosdep update --rosdistro jazzy
          rosdep install --from-paths src --ignore-src -y --rosdistro jazzy \
            --skip-keys "python3-pybullet-pip python3-rosbags-pip python3-foxglove-sdk-pip"
      - name: Python packages (pinned to the system numpy)
        run: |
          python3 -c 'import numpy; print(f"numpy=={numpy.__version__}")' > /tmp/constraints.txt
          pip install -c /tmp/constraints.txt .wheels/pybullet-*.whl 'rosbags>=0.11,<0.12' 'foxglove-sdk>=0.30.3,<0.31' \
            'cyclonedds>=11.0.1,<12'
      - name: colcon build
        run: |
          source /opt/ros/jazzy/setup.bash
          colcon build --symlink-install --base-paths src --event-handlers console_cohesion+
      - name: colcon test
        run: |
          source /opt/ros/jazzy/setup.bash
          colcon test --base-paths src --event-handlers console_cohesion+
          colcon test-result --verbose
      - name: Test logs
        if: failure()
        uses: actions/upload-artifact@v4
        with:
          name: colcon-log
          path: log/

  dev-test:
    name: ./dev test (Python 3.11, no ROS)
    runs-on: ubuntu-latest
    timeout-minutes: 30
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: '3.11'
      - name: ./dev test
        env:
          PYTHON: python
        run: ./dev test
