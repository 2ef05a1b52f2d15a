"""runtime.middleware: when the suite's Fast DDS profile is used, and that it says what
the module says (a default writer profile that only sets the NACK suppression)."""
import xml.etree.ElementTree as ET

import pytest
from scara_runtime.middleware import PROFILE, use_suite_profile

NS = {'p': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}


def test_it_is_used_on_fast_dds_without_a_profile_of_the_users():
    for environ in ({}, {'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp'},
                    {'RMW_IMPLEMENTATION': 'rmw_fastrtps_dynamic_cpp'},
                    {'FASTRTPS_DEFAULT_PROFILES_FILE': ''}):
        assert use_suite_profile(environ) == str(PROFILE)
        assert environ['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(PROFILE)


@pytest.mark.parametrize('environ', [
    {'FASTRTPS_DEFAULT_PROFILES_FILE': '/home/me/mine.xml'},
    {'FASTDDS_DEFAULT_PROFILES_FILE': '/home/me/mine.xml'},
    {'RMW_FASTRTPS_USE_QOS_FROM_XML': '1'},
    {'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'},
])
def test_a_users_own_set_up_is_left_alone(environ):
    before = dict(environ)
    assert use_suite_profile(environ) is None
    assert environ == before


def test_the_profile_only_sets_the_writers_nack_suppression_to_10_ms():
    root = ET.parse(PROFILE).getroot()
    writers = root.findall('p:data_writer', NS)
    assert len(root) == 1 and len(writers) == 1
    assert writers[0].get('is_default_profile') == 'true'
    times = writers[0].findall('*')
    assert [t.tag.split('}')[1] for t in times] == ['times']
    (duration,) = times[0].findall('*')
    assert duration.tag.endswith('nackSupressionDuration')  # Fast DDS's own spelling
    assert (int(duration.find('p:sec', NS).text), int(duration.find('p:nanosec', NS).text)) \
        == (0, 10_000_000)
