"""The suite's Fast DDS profile: one timed event per reader every 10 ms, not one per sample.

When a reliable writer sends a sample to a reader in another process, Fast DDS
marks it "underway" and arms a NACK-suppression event; with its default
duration of 0 the event fires at once, so the writer's event thread (dds.ev)
wakes and takes the writer's lock for every sample: 2 500 wakes a second for one
1 kHz topic with one reliable reader here. ``fastdds_profile.xml`` sets the
duration to 10 ms, so one event turns every sample sent in those 10 ms back into
"unacknowledged": ~250 wakes a second (test/nodes/test_middleware_profile.py).
Measured on the container loop with the loop benchmark's observer, interleaved
with Fast DDS's default: dds.ev.0 from 3.2 % to 0.7-0.9 % of a core, the process
from 31-32 % to 24-27 %.

What it changes: a NACK for a sample sent less than 10 ms before is answered when
the 10 ms are up, so a sample lost on the way is repaired up to 10 ms later.
Reliability, durability, history and depth stay the ROS QoS each node asks for
(rmw_fastrtps applies them over the profile).

A user's own Fast DDS set-up wins: with FASTDDS_DEFAULT_PROFILES_FILE or
FASTRTPS_DEFAULT_PROFILES_FILE set, RMW_FASTRTPS_USE_QOS_FROM_XML set, or
another RMW chosen, nothing is changed. No rclpy import here: runtime.startup
calls ``use_suite_profile`` before rclpy.init creates the participant.
"""
from __future__ import annotations

import os
import pathlib
from typing import MutableMapping

PROFILE = pathlib.Path(__file__).with_name('fastdds_profile.xml')
#: The variables Fast DDS (2.x and 3.x) reads its XML profiles file from.
PROFILE_VARIABLES = ('FASTDDS_DEFAULT_PROFILES_FILE', 'FASTRTPS_DEFAULT_PROFILES_FILE')


def use_suite_profile(environ: MutableMapping[str, str] = os.environ) -> str | None:
    """Point Fast DDS at the suite's profile unless the user has a set-up of their own;
    the path used, or None when nothing was changed."""
    rmw = environ.get('RMW_IMPLEMENTATION') or 'rmw_fastrtps_cpp'  # Jazzy's default
    if (not rmw.startswith('rmw_fastrtps')
            or any(environ.get(name) for name in PROFILE_VARIABLES)
            or environ.get('RMW_FASTRTPS_USE_QOS_FROM_XML')):
        return None
    environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(PROFILE)
    return str(PROFILE)
