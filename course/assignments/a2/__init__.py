"""Assignment 2 template (a package only so that type checkers tell it from the solution)."""
