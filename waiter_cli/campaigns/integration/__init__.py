"""The ``integration`` campaign kind (thesis Table 9): kind.py, params.py (profiles), report.py."""
