"""What a person reads: the paper's figures (:mod:`.plots`), a plan's figures
(:mod:`.plan_figures`), the robot in motion (:mod:`.animation`) and the reproduction of the
paper's results (:mod:`.reproduce`: computed by :mod:`.summary`, rendered by :mod:`.report`).
Stands on :mod:`asymbot.analysis`, :mod:`asymbot.planning`, :mod:`asymbot.motion` and
:mod:`asymbot.robot`."""
