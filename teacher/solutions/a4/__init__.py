"""Assignment 4 reference solution."""
