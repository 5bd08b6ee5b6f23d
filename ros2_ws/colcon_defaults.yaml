# colcon defaults of the workspace (ros2_ws/bootstrap.sh points COLCON_DEFAULTS_FILE here).
build:
  base-paths: ["../src"]
  build-base: build
  install-base: install
  symlink-install: true
  cmake-args: ["-DBUILD_TESTING=OFF"]
test:   # colcon test --packages-select <package>: one package's tests alone (make test runs them all)
  base-paths: ["../src"]
  build-base: build
  install-base: install
  event-handlers: ["console_cohesion+"]
