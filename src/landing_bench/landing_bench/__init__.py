"""Benchmarks and campaigns of the landing system: the closed loop in process, whole simulated landings through the
graph, replays, the pose estimator, the driver and DDS. Built on the flight packages and the orchestrator; nothing
that flies depends on it."""
