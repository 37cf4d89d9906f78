"""The integrated task as a py_trees behaviour tree: one leaf per skill (``leaves``,
``drive_leaves``), the tree built from the profile (``tree``), its trace (``trace``), and
the geometry and base motions the leaves need (``geometry``, ``motion``, ``surface``).
The ``integration`` campaign kind (``campaigns/integration``) runs it."""
