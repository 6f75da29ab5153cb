# syntax=docker/dockerfile:1
# The worm workspace on ROS 2 Jazzy (Ubuntu 24.04, Python 3.12), built with colcon.
#   docker build -f docker/Dockerfile -t worm:jazzy .        (from the repository root)
#   docker compose -f docker/compose.yaml --profile sim up   (see docker/README.md)
# Tests inside the image:
#   docker run --rm worm:jazzy bash -c 'colcon test && colcon test-result --verbose'

ARG ROS_DISTRO=jazzy

# pybullet has no wheel for Python 3.12: build one from the sdist (several minutes).
FROM ros:${ROS_DISTRO}-ros-base AS pybullet
ARG PYBULLET_VERSION=3.2.7
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
# Ubuntu's own packages of the base image's release: their versions follow the release.
# hadolint ignore=DL3008
RUN apt-get update \
    && apt-get install -y --no-install-recommends \
        build-essential python3-dev python3-numpy python3-pip python3-setuptools python3-wheel \
    && rm -rf /var/lib/apt/lists/*
# No build isolation: the build sees the system numpy (1.26), so pybullet has numpy support.
RUN pip wheel --no-deps --no-build-isolation --no-cache-dir --wheel-dir /wheels \
        "pybullet==${PYBULLET_VERSION}"

FROM ros:${ROS_DISTRO}-ros-base
# true: also install cyclonedds (Python), which worm_dds (the built-in runtime), its tests (run by
# colcon test) and `worm topic | param` use. Nodes under rclpy never load it.
ARG DDS_BACKEND=true
ARG WORM_UID=1000
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
# Ubuntu 24.04 marks its Python as externally managed; the pip packages below go to
# /usr/local beside the system ones, pinned so that pip never replaces the system numpy.
ENV PIP_BREAK_SYSTEM_PACKAGES=1 \
    PIP_NO_CACHE_DIR=1 \
    PYTHONUNBUFFERED=1
WORKDIR /ws

# A user for the nodes (uid 1000 as on most hosts, so bags written to a mounted folder belong
# to the host user), in dialout for the LX-16A adapter's serial port.
RUN userdel --remove ubuntu 2>/dev/null || true \
    && useradd --create-home --uid "${WORM_UID}" --groups dialout --shell /bin/bash worm \
    && chown worm:worm /ws

# System dependencies from the package manifests alone, so that a code change keeps this layer.
# The two pip keys are installed below instead: pybullet from the wheel built above, rosbags
# within worm's version range.
COPY --chown=worm:worm src/worm_msgs/package.xml src/worm_msgs/
COPY --chown=worm:worm src/worm_description/package.xml src/worm_description/
COPY --chown=worm:worm src/worm_common/package.xml src/worm_common/
COPY --chown=worm:worm src/worm_dds/package.xml src/worm_dds/
COPY --chown=worm:worm src/worm_cli/package.xml src/worm_cli/
COPY --chown=worm:worm src/worm_gait/package.xml src/worm_gait/
COPY --chown=worm:worm src/worm_control/package.xml src/worm_control/
COPY --chown=worm:worm src/worm_driver/package.xml src/worm_driver/
COPY --chown=worm:worm src/worm_sim/package.xml src/worm_sim/
COPY --chown=worm:worm src/worm_bag/package.xml src/worm_bag/
COPY --chown=worm:worm src/worm_analysis/package.xml src/worm_analysis/
COPY --chown=worm:worm src/worm_view/package.xml src/worm_view/
COPY --chown=worm:worm src/worm_bringup/package.xml src/worm_bringup/
# hadolint ignore=DL3008
RUN apt-get update \
    && apt-get install -y --no-install-recommends python3-pip "ros-${ROS_DISTRO}-rmw-cyclonedds-cpp" \
    && rosdep update --rosdistro "${ROS_DISTRO}" \
    && rosdep install --from-paths src --ignore-src -y --rosdistro "${ROS_DISTRO}" \
        --skip-keys "python3-pybullet-pip python3-rosbags-pip python3-foxglove-sdk-pip" \
    && rm -rf /var/lib/apt/lists/*

COPY --from=pybullet /wheels /tmp/wheels
RUN python3 -c 'import numpy; print(f"numpy=={numpy.__version__}")' > /tmp/constraints.txt \
    && pip install --no-cache-dir -c /tmp/constraints.txt /tmp/wheels/pybullet-*.whl \
        "rosbags>=0.11,<0.12" "foxglove-sdk>=0.30.3,<0.31" \
    && if [ "${DDS_BACKEND}" = true ]; then \
        pip install --no-cache-dir -c /tmp/constraints.txt "cyclonedds>=11.0.1,<12"; fi \
    && rm -rf /tmp/wheels /tmp/constraints.txt

# Entrypoint: ROS and the workspace sourced, then the command (a shell by default). The single
# quotes are meant: the variables expand when the script runs.
# hadolint ignore=SC2016
RUN printf '%s\n' '#!/bin/bash' 'set -e' \
        'source "/opt/ros/${ROS_DISTRO}/setup.bash"' 'source /ws/install/setup.bash' \
        'exec "$@"' > /usr/local/bin/worm-entrypoint \
    && chmod 0755 /usr/local/bin/worm-entrypoint \
    && printf '%s\n' 'source "/opt/ros/${ROS_DISTRO}/setup.bash"' \
        'source /ws/install/setup.bash' >> /home/worm/.bashrc

USER ${WORM_UID}
COPY --chown=worm:worm pyproject.toml ./
COPY --chown=worm:worm src src
RUN . "/opt/ros/${ROS_DISTRO}/setup.sh" \
    && colcon build --symlink-install --event-handlers console_cohesion+

ENTRYPOINT ["/usr/local/bin/worm-entrypoint"]
CMD ["bash"]
