"""Closed-loop control: computed-torque tracking of the paper's simulations
(:mod:`.computed_torque`) and model predictive control under the effort limits (:mod:`.mpc`).
Stands on :mod:`asymbot.export` (the MuJoCo plant), :mod:`asymbot.planning`, :mod:`asymbot.motion`
and :mod:`asymbot.robot`."""
