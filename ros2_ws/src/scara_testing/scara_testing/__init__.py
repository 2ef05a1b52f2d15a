"""What the tests and the benches share, importable wherever the workspace is sourced:
``ros`` (installed executables as processes, a client node over DDS, captures, and the
pytest fixtures), ``two_hosts`` (two network namespaces), ``offline_run`` (a closed loop
without ROS) and ``browser`` (headless Chromium)."""
