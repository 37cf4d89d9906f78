"""Dual-arm tray manipulation (thesis Table 6): Pinocchio IK, the mirror method, Cartesian
paths, OMPL joint-space planning, time parameterisation (pure cores), and the PyBullet
side (planning-client collision checker, execution, grasp model) in ``sim_*.py``."""
