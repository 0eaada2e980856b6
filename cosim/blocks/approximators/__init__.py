"""Function approximators used by adaptive and learning controllers: Gaussian RBF networks,
polynomial bases."""
