"""A cell of arms (issue 37), so far the one figure that needs no cell: the cost of one
arm's container loop (reference, simulator, controller, state publisher at 1 kHz) with the
in-process rule (runtime.intra_process: a topic only hosted nodes hear is handed over
in-process, not written to DDS) and without it (``--no-intra-process``), side by side,
``seconds`` each with the benchmark's observer on three topics. N = 1, 2, 4 and 8 arms
on one clock come with the cell's simulator.
"""
from __future__ import annotations

from loop import Observer, measure  # beside this script


def bench_cell(seconds: float = 20.0) -> dict:
    observer = Observer()
    try:
        rule = measure('container', seconds, observer)
        without = measure('container', seconds, observer,
                          container_args=('--no-intra-process',))
    finally:
        observer.close()

    def row(run):
        return {'cpu': run['cpu_total'], 'lost': run['joint_states_lost']
                + run['controller_state_lost'], 'reaction_p99_ms': run['reaction_p99_ms']}
    return {'one_arm': {'in_process': row(rule), 'over_dds': row(without),
                        'ratio': rule['cpu_total'] / without['cpu_total'],
                        'seconds': seconds}}


def show(result: dict) -> None:
    one = result['one_arm']
    for name, label in (('in_process', 'with the in-process rule'),
                        ('over_dds', 'every topic over DDS (--no-intra-process)')):
        run = one[name]
        print(f"one arm, {label:<42} CPU {run['cpu'] * 100:5.1f} %   lost {run['lost']}   "
              f"reaction p99 {run['reaction_p99_ms']:.3f} ms")
    print(f"the rule's cost against DDS: {one['ratio']:.2f}x over {one['seconds']:g} s each")
