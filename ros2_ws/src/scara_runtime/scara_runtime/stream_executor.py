"""A lean executor for stream nodes: one rcl wait set, absolute-deadline schedules, no tasks.

rclpy's SingleThreadedExecutor rebuilds its entity lists, an ExitStack and a
wait set, and wraps every callback in a coroutine Task, on each spin: at
1 kHz that overhead is most of a node's CPU (DESIGN §4). EventsExecutor is
cheaper but never ran the callbacks of a node with several subscriptions here
and ignored SIGTERM. ``StreamExecutor`` keeps one wait set for the
subscriptions, timers and services of its nodes, takes *every* message that is
ready (in the order the subscriptions were created, so a node can ask for its
setpoints before its states) and calls the callbacks directly. A message is taken
as its bytes and read by runtime.cdr_reader (a third of rclpy's conversion), for
every type that module reads.

Fixed-rate work runs here too: a node lists schedules in ``node.rate_schedules``
(objects with ``start()``, ``next_deadline()`` in monotonic ns and
``run_due(now)``: runtime.fixed_rate.FixedRate, attached with ``add_schedule``, or,
under ``use_sim_time``, runtime.sim_time's schedules on the ROS clock). An *event
driven* schedule's next deadline may be None (waiting for a /clock, or a
controller's answer): the spinning thread then waits until the wait thread has
handled what came, never spinning while time stands still. A tick that what came
made due is run by the wait thread itself, at once (a lockstep simulator's next
tick once the answer is in, a reference's tick once the /clock is): no hand-over
between the threads on the loop's path.
The spinning thread runs them, sleeping until the earliest deadline; a second
thread waits on the middleware's entities, and one lock keeps every callback
and tick one at a time, so nodes see a single thread. (One rmw_wait costs
~30 us of CPU here, attaching and detaching every entity: a 1 kHz schedule
that waited through it paid that every tick; a sleep does not, and the wait
thread wakes only when something comes.) Raw subscriptions (a recorder's, a
bridge's: thousands of messages a second that only need to be stored or
forwarded) are then not waited on at all: every message they hold is taken
after each tick, so they cost no wake-up of their own. Several nodes can
share one executor (one process: the container).

Entities created while spinning (a recorder subscribing to topics as they are
discovered) join within PARAMETER_POLL_NS. Services are answered: the node's
own at once, the six parameter services every
node has within PARAMETER_POLL_NS (rmw_wait attaches each waited entity on each
call, so they join the wait set every 50 ms only). Waitables (an rclpy ActionServer is one) are
waited on too: when one is ready its data is taken and its ``execute`` runs as a
task. Tasks (``create_task``, which the action server uses for goal execution)
are coroutines stepped after every wake until they finish; while one is
pending the wait lasts at most TASK_POLL_NS. Clients and guard conditions are
not waited on: nodes with clients use the SingleThreadedExecutor; QoS event
handlers (also waitables) are skipped.
Canceled timers are not waited on. rcl wakes a wait on a timer of the ROS clock
whenever the clock is set past the timer's next call, and a canceled timer is never
called, so its next call stays in the past: under /clock at 1 kHz a canceled timer (the
controller's action monitor, before its feedback followed the joint states) ended 2 000
waits a second that found nothing ready, and a
lockstep container ran a quarter slower (runs alternated: 2.6-3.1x real time against
3.4-3.9x). A timer reset from the spinning thread is waited on from the wait
thread's next wake.
A subscription with a ``batch_callback`` attribute gets every message ready at once in
one call, oldest first (the controller answers the newest joint states of a backlog
and skips the stale ones). A callback that raises is logged with its traceback
(throttled) and the node goes on; a service callback that raises is answered with
success = false and the error (runtime.services.failure_response), never left
without an answer. SIGINT and
SIGTERM shut the context down (rclpy's handlers); the wait wakes within
``poll`` seconds and spin() returns.
"""
from __future__ import annotations

import contextlib
import ctypes
import threading
import time
import traceback
from typing import Callable

from rclpy.event_handler import EventHandler
from rclpy.node import Node
from rclpy.task import Task

from . import rclpy_adapter as rcl
from .cdr_reader import reader
from .fixed_rate import FixedRate
from .services import Deferred, failure_response
from .sim_time import ClockedSchedule
from .throttled_log import ThrottledLog

_PR_SET_TIMERSLACK = 29
#: How long an error is given to turn out a shutdown's (s).
SHUTDOWN_RACE_S = 1.0
#: How often (ns) the parameter services of the nodes are waited on.
PARAMETER_POLL_NS = 50_000_000
#: The longest wait while a task is pending (ns).
TASK_POLL_NS = 1_000_000
_PARAMETER_SERVICES = ('describe_parameters', 'get_parameter_types', 'get_parameters',
                       'list_parameters', 'set_parameters', 'set_parameters_atomically')


def _is_parameter_service(service) -> bool:
    return service.srv_name.rsplit('/', 1)[-1] in _PARAMETER_SERVICES


def reduce_timer_slack(nanoseconds: int = 1000) -> None:
    """Linux wakes a waiting thread up to its timer slack (50 us by default) late; 1 us
    halves the median lateness of a 1 kHz schedule here. Best effort: elsewhere a no-op."""
    try:
        ctypes.CDLL(None).prctl(_PR_SET_TIMERSLACK, nanoseconds, 0, 0, 0)
    except (OSError, AttributeError):
        pass


def _shutting_down(context) -> bool:
    """Whether an error the executor met is a shutdown's: rclpy's signal handler shuts the
    context down from a thread of its own, so a take or a wait in flight can fail
    (\"Unable to convert call argument\") a moment before ``context.ok()`` turns false.
    Waits up to SHUTDOWN_RACE_S for it to."""
    deadline = time.monotonic() + SHUTDOWN_RACE_S
    while context.ok():
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.01)
    return True


class StreamExecutor:
    """Spins its nodes' subscriptions, timers, services and schedules until shutdown."""

    def __init__(self, poll: float = 0.1, batch: float = 0.0) -> None:
        """``batch`` (s): at least this long between two waits, so that one wake takes
        every message that came meanwhile (a recorder at 5 kHz of messages wakes 1 / batch
        times a second, not once a message; the subscriptions' depth must hold a batch).
        Only for nodes without deadlines of their own: schedules still wake it on time."""
        self.poll_ns = int(poll * 1e9)
        self.batch_ns = int(batch * 1e9)
        self.nodes: list[Node] = []
        self._tasks: list[tuple[Task, ThrottledLog | None]] = []
        self._lock = threading.Lock()
        self._polling = False  # raw subscriptions taken after each tick, not waited on
        self._polled: list = []
        #: called after every round of ticks and of callbacks
        #: (runtime.intra_process.deliver_after_ticks)
        self.after_ticks: list[Callable[[], None]] = []
        self._handled = threading.Event()  # set by the wait thread for event-driven schedules
        self._event_driven = False
        self._schedules: list = []
        self._serve_waiting = False  # the wait thread wants the lock
        self._sleep_until: int | None = None  # the spinning thread's next deadline
        self._asleep = False  # it waits for that deadline (it ticks next otherwise)
        #: kind: {handle pointer: (entity, its node's log)} of the wait thread's wait sets
        self._ready_map: dict[str, dict] = {}

    def add_node(self, node: Node) -> None:
        if node in self.nodes:
            return
        if list(node.clients):
            raise ValueError(f'{node.get_name()}: StreamExecutor does not serve clients; '
                             'use the SingleThreadedExecutor')
        self.nodes.append(node)
        node.executor = self  # what an action server asks for its tasks (calls add_node)

    def wake(self) -> None:
        """rclpy calls this when a node's entities change: the wait sets are rebuilt within
        PARAMETER_POLL_NS anyway, so there is nothing to do."""

    def remove_node(self, node: Node) -> None:
        if node in self.nodes:
            self.nodes.remove(node)

    def create_task(self, callback, *args, **kwargs) -> Task:
        """Run ``callback(*args, **kwargs)`` (a coroutine function or a plain one) as a task:
        stepped now and after every wake until done; an exception is logged."""
        task = Task(callback, args, kwargs, executor=self)
        self._step(task, None)
        if not task.done():
            self._tasks.append((task, None))
        return task

    def _step(self, task: Task, log: ThrottledLog | None) -> None:
        task()
        if task.done() and task.exception() is not None and self.nodes:
            error = task.exception()
            (log or ThrottledLog(self.nodes[0].get_logger())).error(
                'task', 'task failed:\n' + ''.join(traceback.format_exception(error)))

    def _run_tasks(self) -> None:
        pending = self._tasks
        self._tasks = []
        for task, log in pending:
            self._step(task, log)
            if not task.done():
                self._tasks.append((task, log))

    def _entity_counts(self) -> tuple[int, ...]:
        return tuple(len(list(entities)) for n in self.nodes
                     for entities in (n.subscriptions, n.timers, n.services, n.waitables))

    def spin(self) -> None:
        reduce_timer_slack()
        context = self.nodes[0].context
        schedules = [s for n in self.nodes for s in getattr(n, 'rate_schedules', ())]
        if not schedules:
            self._serve(context)
            return
        # The schedules run on this thread, between plain sleeps; the middleware's entities
        # are waited on by a second thread. One lock keeps the callbacks one at a time.
        # (a process of timer-like schedules alone takes its raw subscriptions as they come)
        self._polling = not all(getattr(s, 'timer_like', False) for s in schedules)
        self._schedules = schedules
        self._event_driven = any(getattr(s, 'event_driven', False) for s in schedules)
        server = threading.Thread(target=self._serve, args=(context,), name='stream-wait',
                                  daemon=True)
        for schedule in schedules:
            schedule.start()
        server.start()
        try:
            self._run_schedules(context, schedules)
        except Exception:
            if not _shutting_down(context):
                raise
        finally:
            server.join(2 * self.poll_ns * 1e-9 + 1.0)

    def _earliest(self, schedules) -> int | None:
        """The earliest deadline of the schedules (monotonic ns), None if every one waits
        for a message."""
        deadlines = [d for d in (s.next_deadline() for s in schedules) if d is not None]
        return min(deadlines) if deadlines else None

    def _plan_sleep(self, schedules) -> int | None:
        """What this thread sleeps until (the lock held): the wait thread wakes it only for
        a deadline earlier than that, and runs no tick while it is awake."""
        until = self._sleep_until = self._earliest(schedules)
        self._asleep = until is None or until > time.monotonic_ns()
        return until

    def _run_schedules(self, context, schedules) -> None:
        lock, handled = self._lock, self._handled
        with lock:
            until = self._plan_sleep(schedules)
        while True:
            pause = (until - time.monotonic_ns()) if until is not None else self.poll_ns
            if pause > 0:
                if self._event_driven:  # a message may make a schedule due earlier: the
                    handled.wait(pause * 1e-9)  # wait thread says so (_tick_if_due)
                    handled.clear()
                    self._asleep = False
                else:
                    time.sleep(pause * 1e-9)
            # simulated time flat out never sleeps, nor does a schedule that is behind (an
            # overloaded machine): hand the lock to the wait thread's work, or its timers
            # (/diagnostics), services and subscriptions would wait for ever
            while self._serve_waiting and (self._event_driven or pause <= 0):
                time.sleep(50e-6)
            with lock:
                if not context.ok():
                    return
                self._tick(schedules, time.monotonic_ns())
                until = self._plan_sleep(schedules)

    def _tick(self, schedules, now_ns: int) -> None:
        """The schedules' due ticks, then the raw subscriptions and the after-tick hooks
        (the lock held)."""
        for schedule in schedules:
            schedule.run_due(now_ns)
        for sub, log in self._polled:
            self._drain(sub, log)
        for hook in self.after_ticks:
            hook()

    def _serve(self, context) -> None:
        try:
            while context.ok():  # again whenever a node adds or removes an entity
                self._spin_entities(context)
        except Exception:
            if not _shutting_down(context):
                raise
            # shut down by SIGINT/SIGTERM in the middle of a wait or a take: done

    def _spin_entities(self, context) -> None:
        counts = self._entity_counts()
        subscriptions = [(s, ThrottledLog(n.get_logger())) for n in self.nodes
                         for s in n.subscriptions]
        if self._polling:  # raw subscriptions are taken after every tick instead
            self._polled = [(s, log) for s, log in subscriptions if s.raw]
            subscriptions = [(s, log) for s, log in subscriptions if not s.raw]
        timers = [(t, ThrottledLog(n.get_logger())) for n in self.nodes for t in n.timers]
        services = [(s, ThrottledLog(n.get_logger())) for n in self.nodes for s in n.services]
        # rmw_wait attaches every entity on every call: the parameter services (six per
        # node) join the wait only every PARAMETER_POLL seconds, the rest every time
        calls = [s for s in services if not _is_parameter_service(s[0])]
        waitables = [(w, ThrottledLog(n.get_logger())) for n in self.nodes for w in n.waitables
                     if not isinstance(w, EventHandler)]
        extra = [0] * 6  # what the waitables hold: subscriptions, guards, timers, clients, ...
        for waitable, _ in waitables:
            extra = [a + b for a, b in zip(extra, rcl.waitable_counts(waitable))]
        with contextlib.ExitStack() as stack:
            rcl.hold(stack, context, [e for e, _ in subscriptions + timers + services],
                     [w for w, _ in waitables])

            def sizes(services_waited: int) -> list[int]:
                return [len(subscriptions) + extra[0], extra[1], len(timers) + extra[2],
                        extra[3], services_waited + extra[4], extra[5]]
            fast = rcl.wait_set(sizes(len(calls)), context)
            full = rcl.wait_set(sizes(len(services)), context)
            # what each wait set is filled with before a wait, the handles looked up once
            fill = {id(w): (rcl.adder(w, 'subscription', [s for s, _ in subscriptions]),
                            rcl.adder(w, 'service', [s for s, _ in waited]))
                    for w, waited in ((fast, calls), (full, services))}
            # a ready handle's entity and its log (the wait says which, in order)
            self._ready_map = {kind: {rcl.pointer(e): (e, log) for e, log in entities}
                               for kind, entities in (('subscription', subscriptions),
                                                      ('timer', timers),
                                                      ('service', services))}
            next_full = last_wake = 0
            while context.ok():
                now = time.monotonic_ns()
                if now >= next_full:
                    if self._entity_counts() != counts:
                        return  # rebuild the wait sets
                    wait_set, next_full = full, now + PARAMETER_POLL_NS
                else:
                    wait_set = fast
                wait_set.clear_entities()
                add_subscriptions, add_services = fill[id(wait_set)]
                add_subscriptions()
                for timer, _ in timers:  # a canceled one is left out (module docstring)
                    rcl.add_timer(wait_set, timer)
                add_services()
                for waitable, _ in waitables:
                    waitable.add_to_wait_set(wait_set)
                timeout = min(self.poll_ns, next_full - now)
                if self._tasks:
                    timeout = min(timeout, TASK_POLL_NS)
                if self.batch_ns:  # let a batch of messages gather first
                    pause = last_wake + self.batch_ns - time.monotonic_ns()
                    if pause > 0:
                        time.sleep(pause * 1e-9)
                    last_wake = time.monotonic_ns()
                wait_set.wait(max(0, timeout))
                self._serve_waiting = True
                with self._lock:
                    self._serve_waiting = False
                    if not context.ok():
                        return
                    self._handle(wait_set, waitables)
                    wake = self._tick_if_due() if self._event_driven else True
                    if not self._event_driven:
                        for hook in self.after_ticks:
                            hook()
                if self._event_driven and wake:
                    self._handled.set()

    def _tick_if_due(self) -> bool:
        """What came made an event-driven schedule due (a controller's answer, a /clock):
        its tick runs here, at once, with no hand-over to the spinning thread (a wake of
        it, and the GIL passed, at each tick). Whether that thread must look again: a
        deadline is now earlier than the one it sleeps until (the lock held). A lockstep
        simulator in a process of its own, whose ticks all run here, so no longer wakes
        that thread at each tick to find its deadline (the lockstep warning's) unchanged."""
        schedules = self._schedules
        # That thread awake runs the due ticks as soon as it has the lock: a container
        # flat out, where this thread came for a timer and a tick it ran cost twice one
        # run there (the GIL passed back and forth).
        earliest = self._earliest(schedules) if self._asleep else None
        now = time.monotonic_ns()
        if earliest is not None and earliest <= now:
            self._tick(schedules, now)
            earliest = self._earliest(schedules)
        else:
            for hook in self.after_ticks:
                hook()
        asleep = self._sleep_until
        return earliest is not None and (asleep is None or earliest < asleep)

    def _handle(self, wait_set, waitables) -> None:
        """Everything the wait found ready, in the order of the nodes' entities, then the
        pending tasks. Only the ready ones are looked at: the wait says which (and names
        the waitables' own entities too, an action server's services: theirs to take)."""
        found = self._ready_map
        entities = found['subscription']
        for handle in rcl.ready_in_order(wait_set, 'subscription'):
            if (entry := entities.get(handle)) is not None:
                self._drain(*entry)
        entities = found['timer']
        for handle in rcl.ready_in_order(wait_set, 'timer'):
            if (entry := entities.get(handle)) is not None and rcl.fire_timer(entry[0]):
                self._call(entry[1], entry[0].callback)
        entities = found['service']
        for handle in rcl.ready_in_order(wait_set, 'service'):
            if (entry := entities.get(handle)) is not None:
                self._answer(*entry)
        for waitable, log in waitables:
            if waitable.is_ready(wait_set):
                task = Task(waitable.execute, (waitable.take_data(),), executor=self)
                self._step(task, log)
                if not task.done():
                    self._tasks.append((task, log))
        if self._tasks:
            self._run_tasks()

    def _drain(self, sub, log: ThrottledLog) -> None:
        msg_type, raw, callback = sub.msg_type, sub.raw, sub.callback
        read = None if raw else reader(msg_type)
        if read is not None:  # the bytes, read here: cheaper than rclpy's conversion
            take = rcl.take(sub)

            def take_message(msg_type, raw):
                taken = take(msg_type, True)
                return None if taken is None else (read(taken[0]), taken[1])
        else:
            take_message = rcl.take(sub)
        batch_callback = getattr(sub, 'batch_callback', None)
        if batch_callback is not None:  # every message ready, in one call (newest last)
            batch = []
            while (taken := take_message(msg_type, raw)) is not None:
                batch.append(taken[0])
            if batch:
                self._call(log, batch_callback, batch)
            return
        with_info = rcl.wants_message_info(sub)
        while True:  # spin() checks the context between rounds
            taken = take_message(msg_type, raw)
            if taken is None:
                return
            if with_info:  # (message, {source/received timestamps, sequence numbers})
                self._call(log, callback, taken[0], taken[1])
            else:
                self._call(log, callback, taken[0])

    def _answer(self, service, log: ThrottledLog) -> None:
        request, header = rcl.take_request(service)
        if header is None:
            return
        try:
            response = service.callback(request, service.srv_type.Response())
        except Exception as error:
            log.error('service', f'{service.srv_name} failed:\n{traceback.format_exc()}')
            response = failure_response(service.srv_type, error)
        if isinstance(response, Deferred):  # answered later, by the node
            response.bind(lambda answer: service.send_response(answer, header))
            return
        service.send_response(response, header)

    def _call(self, log: ThrottledLog, callback, *args) -> None:
        try:
            callback(*args)
        except Exception:  # the node lives on; the bug is reported
            if self.nodes[0].context.ok():  # at shutdown a publish fails, harmlessly
                log.error('callback', f'callback failed:\n{traceback.format_exc()}')


def attach_schedule(node: Node, schedule) -> None:
    """Have the node's StreamExecutor run ``schedule`` (a FixedRate, or one of
    runtime.sim_time's)."""
    if not hasattr(node, 'rate_schedules'):
        node.rate_schedules = []
    node.rate_schedules.append(schedule)


def add_schedule(node: Node, period_ns: int, tick: Callable[[int], None],
                 lead_ns: int = 0, ready: Callable[[], bool] | None = None,
                 stats=None, catch_up: bool = True) -> FixedRate | ClockedSchedule:
    """Run ``tick(k)`` every ``period_ns`` on the node's StreamExecutor: on the wall
    clock's grid, or, when the node has ``use_sim_time``, as the ROS clock reaches each
    stamp (runtime.sim_time.ClockedSchedule, whose tick 0 waits for ``ready()`` when
    given); stalls, jumps and failures go to the node's log, throttled, with the
    traceback. With ``stats`` (runtime.diagnostics.RateStats) each tick and each skip is
    counted for /diagnostics. Without ``catch_up`` it is a ROS timer run on the loop's
    thread (a 20 Hz /tf, a watchdog): a tick more than one period late is skipped, with
    the grid started again, silently, and raw subscriptions stay taken as they come
    when the process has no other schedule (``timer_like``). The period may change
    (``set_period``)."""
    log = ThrottledLog(node.get_logger())
    if stats is not None:
        inner = tick

        def tick(k: int) -> None:
            stats.tick()
            inner(k)

    def on_skip(ticks: int) -> None:
        if stats is not None:
            stats.skip(ticks)
        log.warning('skip', f'fell {ticks} periods ({ticks * period_ns * 1e-6:.1f} ms) behind '
                    'real time: skipped ahead')

    def on_error(error: Exception) -> None:
        if node.context.ok():  # a publish racing shutdown fails harmlessly
            log.error('tick', 'loop step failed:\n' + ''.join(
                traceback.format_exception(error)))

    timer_rule = {} if catch_up else {'max_lag': 1}  # (an rcl timer's: no late ticks)
    if uses_sim_time(node):
        def on_jump(jump_ns: int) -> None:
            log.logger.warning(f'the ROS clock jumped {"back" if jump_ns < 0 else "ahead"} by '
                               f'{abs(jump_ns) * 1e-9:.3f} s: the schedule starts again there')
        schedule = ClockedSchedule(period_ns, tick, ros_clock_ns(node), lead_ns,
                                   on_jump=on_jump if catch_up else None, on_error=on_error,
                                   ready=ready, **timer_rule)
    else:
        schedule = FixedRate(period_ns, tick, on_skip if catch_up else None,
                             on_error=on_error, lead_ns=lead_ns, **timer_rule)
    schedule.timer_like = not catch_up
    attach_schedule(node, schedule)
    return schedule


def uses_sim_time(node: Node) -> bool:
    """Whether the node runs on simulated time (rclpy's own ``use_sim_time``)."""
    return bool(node.get_parameter('use_sim_time').value)


def ros_clock_ns(node: Node) -> Callable[[], int]:
    """The node's ROS clock in integer ns, read through its handle (Clock.now() wraps
    every reading in a Time object)."""
    get_now = rcl.clock_reader(node.get_clock())
    return lambda: get_now().nanoseconds


def steady_clock_ns(node: Node) -> Callable[[], int]:
    """What the node's timeouts count on: the monotonic clock, or, under
    ``use_sim_time``, the ROS clock (a paused simulation is then no silence)."""
    return ros_clock_ns(node) if uses_sim_time(node) else time.monotonic_ns
