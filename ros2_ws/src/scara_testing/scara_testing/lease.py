"""The suite's Fast DDS profile with a short participant lease, for a test that needs a
peer forgotten in seconds rather than Fast DDS's default 20 s (a killed process, a cut
link). Used through FASTRTPS_DEFAULT_PROFILES_FILE, which the suite leaves to the user
(scara_runtime.middleware): everything else in the file is the suite's own profile."""
from __future__ import annotations

import pathlib

from scara_runtime.middleware import PROFILE

OPENING = '<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">'


def _time(seconds: float) -> str:
    whole = int(seconds)
    return f'<sec>{whole}</sec><nanosec>{int(round((seconds - whole) * 1e9))}</nanosec>'


def short_lease_profile(path: pathlib.Path, lease: float, announcement: float) -> pathlib.Path:
    """Write the suite's profile with a participant that announces a lease of ``lease`` s
    every ``announcement`` s to ``path``; returns ``path``."""
    if not 0 < announcement < lease:
        raise ValueError(f'expected 0 < announcement < lease, got {announcement}, {lease}')
    suite = PROFILE.read_text(encoding='utf-8')
    if OPENING not in suite:
        raise ValueError(f'{PROFILE}: no {OPENING}')
    participant = (
        f'\n  <participant profile_name="short_lease" is_default_profile="true">'
        f'\n    <rtps><builtin><discovery_config>'
        f'\n      <leaseDuration>{_time(lease)}</leaseDuration>'
        f'\n      <leaseAnnouncement>{_time(announcement)}</leaseAnnouncement>'
        f'\n    </discovery_config></builtin></rtps>'
        f'\n  </participant>')
    path.write_text(suite.replace(OPENING, OPENING + participant, 1), encoding='utf-8')
    return path
