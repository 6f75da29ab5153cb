#!/usr/bin/env bash
# Build ROS 2 interface packages (rosidl, ament_cmake) into a Python venv that holds the PyPI
# ROS 2 wheels (requirements-ros.txt): generated code, libraries and the ament index go under
# the venv itself, so rclpy there imports them with no sourcing. Nothing outside the venv and
# the package folders is read or written.
#   tools/rosidl/build.sh VENV PACKAGE_DIR...
# Build folders stay in VENV/build/rosidl/<package>, so a rebuild is incremental.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
venv=$(cd "$1" && pwd)
shift
py=$venv/bin/python
# The wheels' CMake exports name the include folders of the Python they were built with
# (/opt/python/cpXY-cpXY/...); relocate_wheel_paths.cmake points them at this venv's.
py_include=$("$py" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
np_include=$("$py" -c 'import numpy; print(numpy.get_include())')
if [ ! -f "$py_include/Python.h" ]; then
  echo "rosidl build: no Python.h in $py_include (on Debian/Ubuntu: sudo apt-get install python3-dev)" >&2
  exit 1
fi
export PATH=$venv/bin:$PATH
jobs=$(nproc 2>/dev/null || echo 2)
for src in "$@"; do
  src=$(cd "$src" && pwd)
  name=$(basename "$src")
  build=$venv/build/rosidl/$name
  mkdir -p "$build"
  echo "rosidl build: $name" >&2
  cmake -S "$src" -B "$build" \
    -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$venv" \
    -DCMAKE_INSTALL_PREFIX="$venv" \
    -DPython3_EXECUTABLE="$py" \
    -DBUILD_TESTING=OFF \
    -DCMAKE_PROJECT_INCLUDE="$here/relocate_wheel_paths.cmake" \
    -DWORM_PYTHON_INCLUDE="$py_include" \
    -DWORM_NUMPY_INCLUDE="$np_include"
  cmake --build "$build" -j "$jobs"
  cmake --install "$build"
done
