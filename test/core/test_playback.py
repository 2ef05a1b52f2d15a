"""The player's schedule, topic selection and QoS without ROS (bag.playback); the expected
values are worked by hand in the comments."""
import pytest
from scara_runtime.bag.playback import Playback, playback_qos, selected

S = 1_000_000_000


def test_bag_time_runs_at_the_rate_and_stands_still_while_paused():
    clock = Playback(start_bag_ns=100 * S, now_ns=5 * S, rate=2.0)
    assert clock.bag_ns(6 * S) == 102 * S  # 1 s of wall at rate 2
    assert clock.due_ns(104 * S) == 7 * S  # 4 s of bag: 2 s of wall after 5 s
    clock.pause(6 * S)
    assert clock.bag_ns(60 * S) == 102 * S and clock.due_ns(104 * S) is None
    clock.resume(10 * S)  # resumed 4 s later: the rest is due 4 s later
    assert clock.due_ns(104 * S) == 11 * S
    clock.set_rate(0.5, 11 * S)  # at 104 s of bag; then 1 s of bag takes 2 s
    assert clock.due_ns(105 * S) == 13 * S
    clock.seek(100 * S, 20 * S)
    assert clock.bag_ns(20 * S) == 100 * S


@pytest.mark.parametrize('rate', [0.0, -1.0])
def test_a_rate_that_is_not_positive_is_refused(rate):
    with pytest.raises(ValueError, match='expected a positive number'):
        Playback(0, 0, rate)


TOPICS = ['/scara/joint_states', '/scara/reference', '/tf', '/tf_static']


@pytest.mark.parametrize('kwargs, expected', [
    ({}, TOPICS),
    ({'only': ['/tf']}, ['/tf']),
    ({'regex': '^/scara/'}, TOPICS[:2]),
    ({'only': ['/tf'], 'regex': 'reference'}, ['/scara/reference', '/tf']),  # either
    ({'exclude': ['/tf']}, ['/scara/joint_states', '/scara/reference', '/tf_static']),
    ({'regex': '^/scara/', 'exclude_regex': 'ref'}, ['/scara/joint_states']),
])
def test_topics_are_chosen_as_ros2_bag_play_chooses_them(kwargs, expected):
    assert selected(TOPICS, **kwargs) == expected


def profile(reliability, durability, depth=10):
    return {'history': 'keep_last', 'depth': depth, 'reliability': reliability,
            'durability': durability}


def test_the_qos_is_the_recorded_one_and_the_fallback_where_publishers_differed():
    qos, warning = playback_qos([profile('reliable', 'transient_local', 1)])
    assert qos == {'reliability': 'reliable', 'durability': 'transient_local', 'depth': 1}
    assert warning is None
    qos, warning = playback_qos([profile('reliable', 'transient_local', 1),
                                 profile('best_effort', 'volatile', 100)])
    # one was best effort, one volatile: neither guarantee holds for both
    assert qos == {'reliability': 'best_effort', 'durability': 'volatile', 'depth': 100}
    assert 'offered different QoS' in warning
