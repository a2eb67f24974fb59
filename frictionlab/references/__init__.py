"""Reference trajectories y_d(t), each with analytic derivatives (docs/model.md §5: never typed in)."""

from frictionlab.references import sine  # noqa: F401  (registers it)
