"""The QSIM semantics shared by the engines: transition tables, constraint checks, witness bounds."""
