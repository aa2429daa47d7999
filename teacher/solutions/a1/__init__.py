"""Assignment 1 reference solution."""
