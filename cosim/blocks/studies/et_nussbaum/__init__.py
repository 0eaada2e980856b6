"""Paper 000: event-triggered adaptive neural tracking with Nussbaum gains (stochastic plants)."""
