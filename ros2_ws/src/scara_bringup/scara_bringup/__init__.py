"""Bringing the suite up: the table of its nodes, the container that hosts them,
the launch file."""
