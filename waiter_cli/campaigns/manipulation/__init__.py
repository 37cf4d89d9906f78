"""The ``manipulation`` campaign kind: kind.py (what a trial does, when it passes), params.py (profiles),
report.py (tables, plots)."""
