"""The computed-torque controller's /diagnostics task: its loop, period by period.

``ControllerHealth`` counts what the controller did since the last report: joint
states received and answers computed, the execution time of an answer (mean, max),
the time the output was safe (on the joint states' stamps) and why, the tracking RMS
error per joint, the answers with a saturated joint, and which setpoint source is in
force, and the stale joint states skipped (a backlog after a stall: the newest are
answered). ``check`` reports them and starts the next period: ERROR when the output
was safe for half the period or more, WARN when it was safe at all, when more than
1 % of the states were skipped, or none came; OK otherwise.
"""
from __future__ import annotations

import math

from scara_runtime.diagnostics import ERROR, OK, WARN

#: Safe output for this share of a period or more is an ERROR.
SAFE_ERROR_SHARE = 0.5
#: Stale joint states skipped beyond this share of those received is a WARN (a few, when
#: the scheduler lets two or three arrive together, are the newest-first rule at work).
SKIPPED_WARN_SHARE = 0.01


class ControllerHealth:
    """What one controller did in the current period (``record`` per answer)."""

    def __init__(self, joint_names, now_ns) -> None:
        self.joint_names = list(joint_names)
        self.now_ns = now_ns  # the node's clock: the period's length
        self.received_total = self.answers_total = self.skipped_total = 0
        self._restart()

    def _restart(self) -> None:
        self.since = self.now_ns()
        self.received = self.answers = self.saturated = self.tracked = self.skipped = 0
        self.busy_ns = self.slowest_ns = 0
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

    def record(self, step, busy_ns: int) -> None:
        """One answer (a core.supervisor ControlStep) and how long it took (ns)."""
        self.answers += 1
        self.answers_total += 1
        self.busy_ns += busy_ns
        if busy_ns > self.slowest_ns:
            self.slowest_ns = busy_ns
        stamp = step.stamp_ns
        interval = 0 if self.last_stamp is None else max(0, stamp - self.last_stamp)
        self.last_stamp = stamp
        out = step.output
        if out is None:
            self.safe_ns += interval
            self.safe_reason = step.reason
            return
        self.tracked += 1
        squares = self.squares
        for k, e in enumerate(out.error.tolist()):
            squares[k] += e * e
        if out.saturated.any():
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
                  'stale joint states skipped (total)': self.skipped_total}
        for name, value in zip(self.joint_names, rms):
            values[f'tracking RMS {name}'] = value
        received, safe, reason, skipped = (self.received, self.safe_ns, self.safe_reason,
                                           self.skipped)
        worst = max(rms) if self.tracked else None
        self._restart()
        if received == 0:
            return WARN, 'no joint state in the period (is the simulator running?)', values
        if safe and elapsed > 0 and safe >= SAFE_ERROR_SHARE * elapsed:
            return ERROR, f'safe output for {safe * 1e-9:.2f} s of the period: {reason}', values
        if safe:
            return WARN, f'safe output for {safe * 1e-9:.3f} s: {reason}', values
        said = f'{values["answers"]} answers to {received} joint states'
        if skipped > SKIPPED_WARN_SHARE * received:
            return WARN, (f'{skipped} stale joint states skipped (the controller fell behind '
                          'and answered the newest): ' + said), values
        if worst is not None:
            said += f', tracking RMS up to {worst:.2g} ({source})'
        return OK, said, values
