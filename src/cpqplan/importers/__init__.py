"""Importers from other QSIM planners' model formats."""
