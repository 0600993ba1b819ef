"""Methods: one shared scoring base and the selection methods on it (greedy, convex), the
residual's structure, the loop that runs a method channel by channel, and the independent IDIM-LS
reference fit."""
