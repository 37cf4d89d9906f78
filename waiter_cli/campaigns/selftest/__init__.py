"""The ``selftest`` campaign kind (robot-free runner checks): kind.py."""
