"""Managed nodes: rclpy's lifecycle state machine, with its two traps taken out.

``ManagedNode`` is an rclpy ``LifecycleNode`` (``~/change_state``, ``~/get_state``,
``~/get_available_states``, ``~/get_available_transitions``, ``~/transition_event``,
as rcl_lifecycle serves them, so Nav2's lifecycle_manager and ``ros2 lifecycle``
drive it) with:
- a refused transition: a ChangeState request for a transition the current state does
  not allow is answered ``success = false`` and said in a warning that names the state
  and what it allows. rclpy lets rcl's error out of the service callback, and the
  node dies (rclpy #1209);
- a failed transition: an exception in a transition's work is logged with its reason
  (rclpy turns it into ERROR without a word), and the state machine goes to
  ErrorProcessing, then back to unconfigured (``on_error`` succeeds), as it says;
  ``TransitionRefused`` raised by the work is a FAILURE instead: the node stays where
  it was, and the reason is said;
- ``autostart`` (true, read-only): ``start()``, called at the end of the node's
  constructor, configures and activates it, so a launch without a manager behaves as
  before; false: it waits, unconfigured, for a manager. ``runtime.startup`` holds the
  starts of a process's nodes (``hold_autostart``) until they are all built and wired
  in-process (``release_autostart``), so what a node publishes as it activates (the
  state publisher's latched topics) goes through the process's intra-process
  delivery too.
Only publishers are managed by rclpy, and the suite's nodes use none of its
lifecycle publishers: each node gates its own timers, schedules and callbacks on
``self.active`` / ``self.configured``, set here after every transition. Subclasses
override the ``*_node`` hooks; ``lifecycle_check`` is the /diagnostics task.
"""
from __future__ import annotations

import traceback

from lifecycle_msgs.msg import Transition
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn

from .diagnostics import ERROR, OK, WARN
from .parameter_schema import LIFECYCLE
from .parameters import declare
from .realtime import scheduling

SUCCESS = TransitionCallbackReturn.SUCCESS
FAILURE = TransitionCallbackReturn.FAILURE
#: nodes whose autostart waits for release_autostart (None: nothing held)
_held: list | None = None


def hold_autostart() -> None:
    """From here on a node's ``start()`` waits for ``release_autostart``."""
    global _held
    _held = []


def release_autostart(start: bool = True) -> None:
    """Start the held nodes, in the order they were built (``start`` false: forget
    them, the process is not going on)."""
    global _held
    held, _held = _held or [], None
    for node in held if start else ():
        node.start()


class TransitionRefused(Exception):
    """Raised by a node's transition work: the transition fails (FAILURE), the node stays
    in the state it was in, and the message says why."""


class ManagedNode(LifecycleNode):
    """A lifecycle node whose refused or failed transitions are answered and said."""

    def __init__(self, node_name: str, **options) -> None:
        super().__init__(node_name, **options)
        self._service_change_state.callback = self._on_change_state
        self.active = False
        self.configured = False
        self.state_label = 'unconfigured'
        self.transitions_refused = 0
        self.autostart = declare(self, LIFECYCLE['autostart'])
        self.realtime_priority = declare(self, LIFECYCLE['realtime_priority'])

    # -- what a node does in each transition (override; raise TransitionRefused to fail) --

    def configure_node(self) -> None:
        pass

    def activate_node(self) -> None:
        pass

    def deactivate_node(self) -> None:
        pass

    def cleanup_node(self) -> None:
        pass

    def shutdown_node(self) -> None:
        pass

    # -- the machinery --------------------------------------------------------------------

    def start(self) -> None:
        """With ``autostart``: configure, then activate (the end of the constructor)."""
        if _held is not None:
            _held.append(self)
            return
        if not self.autostart:
            self.get_logger().info('unconfigured: waiting for a lifecycle manager '
                                   '(autostart false)')
            return
        for transition in (Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE):
            if self.transition(transition) != SUCCESS:
                self.get_logger().error(f'autostart stopped in state {self.state_label}')
                return

    def transition(self, transition_id: int) -> TransitionCallbackReturn:
        """Run one transition (allowed from the current state) and update the flags."""
        result = self._LifecycleNodeMixin__change_state(transition_id)
        self.state_label = self._state_machine.current_state[1]
        self.active = self.state_label == 'active'
        self.configured = self.state_label in ('inactive', 'active')
        return result

    def allowed(self) -> dict[str, int]:
        """{label: id} of the transitions the current state allows."""
        return {label: ident for ident, label, *_ in self._state_machine.available_transitions}

    def _on_change_state(self, request, response):
        allowed = self.allowed()
        label, ident = request.transition.label, request.transition.id
        chosen = allowed.get(label) if label else (ident if ident in allowed.values() else None)
        if chosen is None:
            self.transitions_refused += 1
            asked = repr(label) if label else f'id {ident}'
            self.get_logger().warning(
                f'transition {asked} refused: not allowed from {self.state_label} (allowed: '
                f'{", ".join(sorted(allowed)) or "none"})')
            response.success = False
            return response
        response.success = self.transition(chosen) == SUCCESS
        return response

    def _work(self, what: str, hook) -> TransitionCallbackReturn:
        try:
            hook()
        except TransitionRefused as reason:
            self.get_logger().warning(f'{what} refused: {reason}; still {self.state_label}')
            return FAILURE
        except Exception as error:  # rclpy would swallow it: say it, then ErrorProcessing
            self.get_logger().error(f'{what} failed: {error!r}\n'
                                    f'{traceback.format_exc(limit=4)}')
            return TransitionCallbackReturn.ERROR
        return SUCCESS

    def on_configure(self, state) -> TransitionCallbackReturn:
        return self._work('configure', self.configure_node)

    def on_activate(self, state) -> TransitionCallbackReturn:
        return self._work('activate', self.activate_node)

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        self.active = False  # nothing is published from here on
        return self._work('deactivate', self.deactivate_node)

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        self.configured = False
        return self._work('cleanup', self.cleanup_node)

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        self.active = self.configured = False
        return self._work('shutdown', self.shutdown_node)

    def on_error(self, state) -> TransitionCallbackReturn:
        """After a failed transition's ERROR: stop everything, back to unconfigured."""
        self.active = self.configured = False
        for hook in (self.deactivate_node, self.cleanup_node):
            try:
                hook()
            except Exception as error:
                self.get_logger().error(f'error processing: {hook.__name__} failed too: '
                                        f'{error!r}')
        self.get_logger().warning(f'error processing after {state.label}: back to '
                                  'unconfigured (configure it again)')
        return SUCCESS

    def lifecycle_check(self) -> tuple[bytes, str, dict]:
        """The /diagnostics task of every managed node: its lifecycle state."""
        label = self.state_label
        values = {'state': label, 'refused transitions': self.transitions_refused,
                  'autostart': self.autostart, 'scheduling': scheduling()}
        if label == 'active':
            return OK, 'active', values
        if label == 'finalized':
            return ERROR, 'finalized: shut down; restart the node', values
        then = 'activate' if label == 'inactive' else 'configure, then activate'
        return WARN, (f'{label}: not at work until active (scripts/call.sh lifecycle '
                      f'{self.get_name()} {then})'), values
