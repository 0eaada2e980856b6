"""Controllers and observers of the three case-study papers, one sub-package per paper."""
