"""Planning under the actuators' limits (:mod:`asymbot.robot.limits`): geometric paths (:mod:`.paths`),
time-optimal planning along them (:mod:`.plan`) and minimum-effort moves (:mod:`.optimize`).
Stands on :mod:`asymbot.motion` and :mod:`asymbot.robot`."""
