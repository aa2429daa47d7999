"""Assignment 1 template (a package only so that type checkers tell it from the solution)."""
