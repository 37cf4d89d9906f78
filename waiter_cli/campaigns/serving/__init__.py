"""The ``serving`` kind: Table 9 with drinks on the tray, and a shift of several orders (issue 28)."""
