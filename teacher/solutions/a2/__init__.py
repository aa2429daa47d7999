"""Assignment 2 reference solution."""
