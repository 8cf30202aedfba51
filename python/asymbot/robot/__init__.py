"""The robot: its parameters (Table 1, :mod:`.params`), the compiled core built from them
(:mod:`.mechanism`), the mechanism as a cut tree for multibody tools (:mod:`.multibody`), the
model names (:mod:`.types`), the actuators' limits and the singularity margins (:mod:`.limits`)
and the errors (:mod:`.errors`). Every other layer stands on this one;
it imports none of them."""
