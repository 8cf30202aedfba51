"""What a person reads: the paper's figures (:mod:`.plots`), a plan's figures
(:mod:`.plan_figures`), the robot in motion (:mod:`.animation`) and the reproduction of the
paper's results (:mod:`.reproduce`, its markdown in :mod:`.report`). Stands on every layer below
the applications."""
