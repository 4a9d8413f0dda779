"""The ``./sos`` subcommands that run Python code (setup, test and demo are in the ``sos`` script)."""
