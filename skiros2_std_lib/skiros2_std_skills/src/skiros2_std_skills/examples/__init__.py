"""Example skills of the standard library (loaded with it: their description names are kept distinctive)."""
