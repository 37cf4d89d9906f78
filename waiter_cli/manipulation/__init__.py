"""Dual-arm tray manipulation (thesis Table 6): Pinocchio IK, the mirror method, Cartesian
paths, OMPL joint-space planning, time parameterisation (pure cores), the pick and place
sequence (``pick.py``) and its skills ``pick`` / ``place`` (``skills.py``). The PyBullet
side (planning scene, arm execution, grasp model) is in ``waiter_cli.sim``."""
