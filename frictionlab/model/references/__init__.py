"""Reference trajectories y_d(t), each with analytic derivatives (docs/model.md §5: never typed in)."""

from frictionlab.model.registry import REFERENCES

REFERENCES.add_package(__name__, __path__)  # its modules register their blocks, imported as needed
