"""The ``cpqplan`` command line."""
