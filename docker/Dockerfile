# The workspace in a container, set up by the same script as on a host (ros2_ws/bootstrap.sh).
# Build from the repository root:  docker build -f docker/Dockerfile -t cephalopod-twin .
# Run the demo:                     docker run --rm cephalopod-twin
# tests/test_docker.py keeps every COPY source present and the set-up the README's.
FROM python:3.11-slim-bookworm

# The build tools from Debian bookworm, the release the base image pins; their versions are not pinned
# (DL3008), because Debian's point and security updates replace a stable release's package versions.
# hadolint ignore=DL3008
RUN apt-get update \
 && apt-get install -y --no-install-recommends cmake g++ make git \
 && rm -rf /var/lib/apt/lists/*

ENV CEPHALOPOD_PYTHON=python3.11 \
    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
WORKDIR /ws
# What the set-up reads first, so that a change elsewhere keeps the installed wheels' layer.
COPY requirements.txt Makefile pytest.ini pyproject.toml ./
COPY ros2_ws/bootstrap.sh ros2_ws/env.sh ros2_ws/colcon_defaults.yaml ros2_ws/
COPY ros2_ws/scripts ros2_ws/scripts
COPY src src
# The one set-up path, as on a host: venv, wheels, CMake repair, colcon build, compiled kernels.
RUN ros2_ws/bootstrap.sh
# The rest of the repository (.dockerignore leaves out the host's venv, build outputs and runs).
COPY . .
RUN ros2_ws/bootstrap.sh

CMD ["make", "demo"]
