"""controllers: generalized-multiple-scales analysis and control design for slowly varying systems."""
