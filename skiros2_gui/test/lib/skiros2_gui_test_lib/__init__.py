"""Skills for the GUI's tests, screenshots and benchmark (put on the skill managers' PYTHONPATH by the tests)."""
