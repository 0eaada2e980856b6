"""Command-line interface (click); parsing and printing only."""
