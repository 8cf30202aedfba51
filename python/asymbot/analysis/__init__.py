"""Studies of the mechanism: its workspace and singularities by discretization
(:mod:`.workspace`), and the cross-validation of the closed-form dynamics against a general
multibody model (:mod:`.validate`, on the Pinocchio model of :mod:`.pinocchio_model`). Stands on
:mod:`asymbot.motion` and :mod:`asymbot.robot`."""
