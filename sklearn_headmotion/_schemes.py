"""Class names of the head-motion labelling schemes, shared by the labeller and the corpus."""

#: Graf et al.'s patterns: V (fast move and quick return), S (fast move, return and
#: overshoot past the start; the paper's "∽"), / (fast move, no return), P (no clear motion).
GRAF4_CLASSES = ("V", "S", "/", "P")

#: The finer hand labels: ZZ (upright, no motion), UZ (nod only, returning or not),
#: ZU (no nod; fast turn or tilt, returning or not), DZ (head tilts back from neutral),
#: UU (nod and turn together, large), PA (anything else).
FINE6_CLASSES = ("ZZ", "UZ", "ZU", "DZ", "UU", "PA")
