"""controllers: generalized-multiple-scales analysis and control of slowly varying plants."""
