"""The ``pcseg`` command line: one module per subcommand, each with ``add_args`` and ``run``."""
