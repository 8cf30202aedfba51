"""Motions of the robot: the paper's two simulations (:mod:`.paper`), joint- and task-space
trajectories and their checks (:mod:`.trajectories`), and the trajectory files every command
writes and reads (:mod:`.trajectory_csv`). Stands on :mod:`asymbot.robot`."""
