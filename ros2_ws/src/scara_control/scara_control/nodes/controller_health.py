"""The computed-torque controller's /diagnostics task: its loop, period by period.

``ControllerHealth`` counts what the controller did since the last report: joint
states received and answers computed, the execution time of an answer (mean, max),
the time the output was safe (on the joint states' stamps) and why, the tracking RMS
error per joint, the answers with a saturated joint, and which setpoint source is in
force, the stale joint states skipped (a backlog after a stall: the newest are
answered), and the answers that came late: from a joint state older than LATE_PERIODS
periods when answered (its stamp against the node's clock once its effort is written;
the period is the smallest interval between two stamps). ``check`` reports them and
starts the next period: ERROR when the output was safe for half the period or more,
or more than 10 % of the answers came late (the controller cannot keep up); WARN
when it was safe at all, when more than 1 % of the states were skipped or of the
answers came late, or none came; OK otherwise.
"""
from __future__ import annotations

import math

from scara_runtime.diagnostics import ERROR, OK, WARN

#: Safe output for this share of a period or more is an ERROR.
SAFE_ERROR_SHARE = 0.5
#: Stale joint states skipped beyond this share of those received is a WARN (a few, when
#: the scheduler lets two or three arrive together, are the newest-first rule at work).
SKIPPED_WARN_SHARE = 0.01
#: An answer from a joint state older than this many periods when answered is late.
LATE_PERIODS = 2
#: Late answers beyond these shares of the period's answers: WARN, ERROR.
LATE_WARN_SHARE = 0.01
LATE_ERROR_SHARE = 0.10


class ControllerHealth:
    """What one controller did in the current period (``record`` per answer)."""

    def __init__(self, joint_names, now_ns) -> None:
        self.joint_names = list(joint_names)
        self.now_ns = now_ns  # the node's clock: the period's length
        self.received_total = self.answers_total = self.skipped_total = 0
        self.period_ns: int | None = None  # the smallest interval between two stamps
        self._restart()

    def _restart(self) -> None:
        self.since = self.now_ns()
        self.received = self.answers = self.saturated = self.tracked = self.skipped = 0
        self.busy_ns = self.slowest_ns = 0
        self.late = self.oldest_ns = 0
        self.safe_ns = 0
        self.safe_reason: str | None = None
        self.squares = [0.0] * len(self.joint_names)
        self.last_stamp: int | None = getattr(self, 'last_stamp', None)

    def received_state(self) -> None:
        self.received += 1
        self.received_total += 1

    def skipped_states(self, count: int) -> None:
        """Joint states received but not answered: stale, newer ones were already in."""
        self.skipped += count
        self.skipped_total += count
        self.received += count
        self.received_total += count

    def record(self, step, busy_ns: int, age_ns: int = 0) -> None:
        """One answer (a core.supervisor ControlStep), how long it took (ns), and how old
        its joint state was when it was answered (the node's clock less the stamp, ns)."""
        self.answers += 1
        self.answers_total += 1
        self.busy_ns += busy_ns
        if busy_ns > self.slowest_ns:
            self.slowest_ns = busy_ns
        stamp = step.stamp_ns
        interval = 0 if self.last_stamp is None else max(0, stamp - self.last_stamp)
        self.last_stamp = stamp
        if interval and (self.period_ns is None or interval < self.period_ns):
            self.period_ns = interval
        if age_ns > self.oldest_ns:
            self.oldest_ns = age_ns
        if self.period_ns is not None and age_ns > LATE_PERIODS * self.period_ns:
            self.late += 1
        out = step.output
        if out is None:
            self.safe_ns += interval
            self.safe_reason = step.reason
            return
        self.tracked += 1
        squares = self.squares
        for k, e in enumerate(out.error.tolist()):
            squares[k] += e * e
        if True in out.saturated.tolist():  # (numpy's any: ~2 us, at every answer)
            self.saturated += 1

    def check(self, source: str) -> tuple[bytes, str, dict]:
        """(level, message, values) of the period that ends now; the next one starts."""
        elapsed = self.now_ns() - self.since
        rms = [math.sqrt(s / self.tracked) if self.tracked else 0.0 for s in self.squares]
        values = {'joint states received': self.received, 'answers': self.answers,
                  'stale joint states skipped': self.skipped,
                  'execution time mean (us)': (self.busy_ns / self.answers * 1e-3
                                               if self.answers else 0.0),
                  'execution time max (us)': self.slowest_ns * 1e-3,
                  'safe output (s)': self.safe_ns * 1e-9,
                  'safe output reason': self.safe_reason or '',
                  'saturated answers': self.saturated, 'setpoint source': source,
                  'joint states received (total)': self.received_total,
                  'answers (total)': self.answers_total,
                  'stale joint states skipped (total)': self.skipped_total,
                  f'answers late (state older than {LATE_PERIODS} periods)': self.late,
                  'oldest state answered (ms)': self.oldest_ns * 1e-6,
                  'period (ms)': (self.period_ns or 0) * 1e-6}
        for name, value in zip(self.joint_names, rms):
            values[f'tracking RMS {name}'] = value
        received, safe, reason, skipped = (self.received, self.safe_ns, self.safe_reason,
                                           self.skipped)
        answers, late, oldest = self.answers, self.late, self.oldest_ns
        worst = max(rms) if self.tracked else None
        self._restart()
        if received == 0:
            return WARN, 'no joint state in the period (is the simulator running?)', values
        if safe and elapsed > 0 and safe >= SAFE_ERROR_SHARE * elapsed:
            return ERROR, f'safe output for {safe * 1e-9:.2f} s of the period: {reason}', values
        lateness = (f'{late} of {answers} answers ({late / max(answers, 1) * 100:.0f} %) from '
                    f'joint states older than {LATE_PERIODS} periods, up to '
                    f'{oldest * 1e-6:.1f} ms')
        if late > LATE_ERROR_SHARE * answers:
            return ERROR, (lateness + ': the controller cannot keep up with the loop (the '
                           'container deployment, --realtime-priority, --lockstep, or a lower '
                           'rate_hz)'), values
        if safe:
            return WARN, f'safe output for {safe * 1e-9:.3f} s: {reason}', values
        said = f'{values["answers"]} answers to {received} joint states'
        if skipped > SKIPPED_WARN_SHARE * received:
            return WARN, (f'{skipped} stale joint states skipped (the controller fell behind '
                          'and answered the newest): ' + said), values
        if late > LATE_WARN_SHARE * answers:
            return WARN, lateness + ': ' + said, values
        if worst is not None:
            said += f', tracking RMS up to {worst:.2g} ({source})'
        return OK, said, values
