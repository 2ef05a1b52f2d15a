"""CommandAge without ROS: commands judged by their delay beyond the learnt floor, on hosts
whose clocks differ by an offset; a partition's backlog refused, a clock step survived.
The expected values are worked by hand in the comments."""
from scara_dynamics.core.command_age import RESYNC_NS, CommandAge

MS = 1_000_000
OFFSET = 37 * 1000 * MS  # the controller host's clock 37 s behind ours
LATENCY = MS // 5  # 0.2 ms over the link


def stream(age, start_ms, count, offset=OFFSET, latency=LATENCY):
    """``count`` commands at 1 kHz from ``start_ms`` (our receive time): accepted or not."""
    results = []
    for k in range(count):
        received = (start_ms + k) * MS
        results.append(age.accept(received - latency - offset, received))
    return results


def test_a_steady_stream_is_accepted_whatever_the_clock_offset():
    age = CommandAge(100 * MS)
    assert all(stream(age, 0, 2000))
    assert age.floor_ns() == OFFSET + LATENCY  # the offset and the latency, together
    assert age.late_ns(5000 * MS - LATENCY - OFFSET, 5000 * MS) == 0


def test_the_backlog_of_a_cut_is_refused_and_the_fresh_commands_after_it_taken():
    age = CommandAge(100 * MS)
    assert all(stream(age, 0, 1000))  # until 1 s
    # cut from 1 s to 4 s: the writer resends what it wrote from 0.9 s to 4 s (the watchdog's
    # steps), all arriving at the heal (4.000 s to 4.010 s)
    heal = 4000
    backlog = [age.accept((900 + 31 * k) * MS - OFFSET, (heal + k // 10) * MS)
               for k in range(100)]
    # a command written at w (ms, our clock) and received at r is late by r - w - 0.2 ms:
    # refused beyond 100 ms: k = 97 (written 3.907 s, received 4.009 s) is 101.8 ms late, k = 98
    # 70.8 ms: the last two are taken
    late = [(heal + k // 10) - (900 + 31 * k) - 0.2 for k in range(100)]
    assert backlog == [lateness <= 100 for lateness in late]
    assert age.refused == sum(lateness > 100 for lateness in late) == 98
    assert all(stream(age, heal + 10, 1000))  # the controller's answers to fresh states


def test_a_step_of_the_controller_hosts_clock_is_learnt_again_after_resync():
    age = CommandAge(100 * MS)
    assert all(stream(age, 0, 1000))
    # its clock steps back 2 s: every command now looks 2 s late, refused for RESYNC_NS,
    # then the floor is learnt again and the stream taken
    after = stream(age, 1000, 2000, offset=OFFSET + 2000 * MS)
    resync = RESYNC_NS // MS
    assert after[:resync] == [False] * resync
    assert all(after[resync:])
