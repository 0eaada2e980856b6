"""Paper 001: predefined-time NN tracking with full-state constraints, and its comparators."""
