"""Assignment 3 reference solution."""
