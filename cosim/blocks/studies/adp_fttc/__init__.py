"""Paper 002: ADP fault-tolerant tracking with BEETS and an NN fault observer."""
