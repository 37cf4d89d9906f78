"""The data folders shipped with waiter: ``campaigns/``, ``scenarios/`` (with ``worlds/`` and
``maps/``), ``robot_models/`` and ``suites/``.

In the repository each entry here is a relative symlink to the top-level folder of that
name (``campaigns -> ../../campaigns``), so the folders stay where users and docs expect
them and an editable install reads them in place. Building a wheel follows the links and
copies the files into ``waiter_cli/_data/`` (``package-data`` in ``pyproject.toml``), so an
installed waiter reads them from site-packages through :func:`waiter_cli.paths.shipped_root`.
"""
